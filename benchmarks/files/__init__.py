"""Files and limits at the edge of the program: images read with clear errors
(:mod:`.imageio`), walking sequences as a video plus ground truth (:mod:`.sequence_files`)
and the resource limits of the command line (:mod:`.limits`)."""
