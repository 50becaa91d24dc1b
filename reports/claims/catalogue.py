"""The claims of the paper, in our words: where it makes each and the check that decides it."""

from __future__ import annotations

from bench_common.results.rules import FLOODED_GROUND, FOUND_FRACTION

from .basis import (
    CANNY_PRECISION_MAX,
    GA_CONVERGED_WITHIN,
    GA_F1_LOW,
    GA_GENERATIONS,
    GA_PLATEAU,
    GA_RECALL_HIGH,
    HIGH_SCORE,
    INEFFECTIVE_F1,
    MATLAB_DEFAULT_PRECISION_MAX,
    MATLAB_TUNED_PRECISION_MIN,
    ONE_SIDED_F1,
    ONE_SIDED_RECALL,
    ROTATED,
    SAME_ACCURACY_BAND,
    SIGNIFICANT_MARGIN,
    TABLE_VIEWS,
    Claim,
)
from .checks import (
    adjustable_advantage,
    blur_defeats_all,
    canny_matlab_thresholds,
    canny_precision_low,
    comparable_accuracy,
    cross_jaccard_csm_sobel,
    csm_improves_on_sm,
    csm_sometimes_best,
    highest_cosine_steps,
    horizontal_vertical,
    jaccard_below_sobel,
    large_gradients_effective,
    no_single_best,
    preadjusted_high,
    sm_fails_complex,
    sm_filters_clutter,
    sm_similar_on_stairs,
    sobel_highest_f1,
    stairs_reliable,
    wearable_hv,
)
from .ga import (
    ga_closer_to_image,
    ga_converges,
    ga_recall_high_f1_low,
    ga_takes_minutes,
)

__all__ = [
    "CLAIMS",
]


_ALL = TABLE_VIEWS

CLAIMS: tuple[Claim, ...] = (
    Claim(
        "highest_cosine_steps",
        "CSM's contours of the steps are the most similar to the image: the highest cosine "
        "(smallest angle) of the methods",
        "cosine of CSM above every other method's on the staircase; the cosine of as many "
        "pixels placed at random, and the excess over it, beside",
        (
            (13, "highest similarity of contours to the original image of steps"),
            (202, "closest to the contours of the original image by the cosine criterion"),
            (204, "most similar matrices of contours to the original image"),
        ),
        highest_cosine_steps,
        _ALL,
    ),
    Claim(
        "jaccard_below_sobel",
        "CSM's Jaccard similarity with the reference edges is lower than Sobel's",
        "jaccard of CSM below Sobel's on the staircase (reference: the true contour; the "
        "paper's: Canny's edges)",
        ((202, "lower than that of the Sobel method"),),
        jaccard_below_sobel,
        _ALL,
    ),
    Claim(
        "cross_jaccard_csm_sobel",
        "The Jaccard similarity between CSM's and Sobel's contours is the highest between "
        "any two methods",
        "pixel-exact Jaccard of each pair of methods' maps on the clean staircase (default "
        "parameters, first evaluation seed: the maps the run saves); CSM-Sobel the highest",
        ((202, "cross Jaccard similarity of the combined method with the Sobel method"),),
        cross_jaccard_csm_sobel,
        ("paper",),
    ),
    Claim(
        "comparable_accuracy",
        "CSM's accuracy on the rectangle, triangle and circle is about the same as the other "
        "methods'",
        f"on each shape, |F1 of CSM - median F1 of the other methods| <= {SAME_ACCURACY_BAND:g}",
        (
            (13, "comparable to the accuracy of such methods"),
            (210, "approximately the same accuracy as other methods"),
            (264, "close in quality of results to other methods"),
        ),
        comparable_accuracy,
        _ALL,
    ),
    Claim(
        "horizontal_vertical",
        "CSM has its advantage where objects are made of horizontal and vertical elements",
        f"CSM's F1 on staircase and door above every other method's, and its lead there "
        f"larger than its margin (lead or gap) on the rectangle rotated {ROTATED:g} deg",
        (
            (109, "detects vertically and horizontally oriented objects well"),
            (264, "horizontally and vertically oriented elements"),
        ),
        horizontal_vertical,
        _ALL,
    ),
    Claim(
        "wearable_hv",
        "CSM is the method to use for obstacles made mainly of horizontal and vertical "
        "elements, as a blind person's wearable camera sees them in a city",
        "on the street obstacles (stairs, curb, pole, bollard, door, pillar; the profile's "
        "obstacle groups that hold every obstacle, a group of fewer left out), CSM's part "
        "recall on the parts that run horizontally in the image (nosings, curb edges, "
        "bases) and on those that run vertically (sides, door leaves), each the mean over "
        "those groups' conditions (clean and every body-camera degradation level; each "
        "condition the mean over obstacles and seeds), above every "
        f"other method's; a part is found when at least {FOUND_FRACTION:g} of its contour "
        "pixels are matched within the profile's max_dist, and by no map that takes more "
        f"than {FLOODED_GROUND:g} of the walkable ground for contour (it marks everything). "
        "A method listed under several labels stands by its first in the profile (sobel: "
        "the thinned one, MATLAB's default; sobel-nothinning is not a competitor)",
        (
            (264, "This is important for navigation of BVIPs in an urban environment"),
            (94, "The presence of clear horizontal contour lines is the basis"),
            (73, "the most important objects are stairs in buildings, vertical elements"),
        ),
        wearable_hv,
        ("default", "tuned"),
    ),
    Claim(
        "stairs_reliable",
        "In simple conditions CSM reliably finds the horizontal and vertical elements of stairs",
        f"CSM's recall on the clean staircase >= {HIGH_SCORE:g} x "
        f"{ONE_SIDED_RECALL['staircase']:g}, the most a 1-px detector can reach there under "
        "the default (inner4) truth, which holds both sides of every step",
        ((79, "reliably detects horizontal and vertical elements of stairs"),),
        stairs_reliable,
        _ALL,
    ),
    Claim(
        "csm_improves_on_sm",
        "CSM, as a rule, significantly improves on the plain submatrix method (SM)",
        f"CSM's F1 at least {SIGNIFICANT_MARGIN:g} above SM's on most clean scenes",
        ((103, "significantly improves the result"),),
        csm_improves_on_sm,
        _ALL,
    ),
    Claim(
        "sm_fails_complex",
        "SM, unlike CSM, cannot find the contours of objects of complex shape",
        f"SM's F1 at least {SIGNIFICANT_MARGIN:g} below CSM's on the triangle and the circle",
        (
            (77, "Qualitative determination of the entire contour of an object of complex"),
            (105, "not being able to determine the contours of objects of complex shape"),
        ),
        sm_fails_complex,
        _ALL,
    ),
    Claim(
        "sm_similar_on_stairs",
        "On stairs, SM and the Sobel and Canny methods give results of similar quality",
        f"on the staircase, |F1 of SM - mean F1 of Sobel and Canny| <= "
        f"{SAME_ACCURACY_BAND:g}; SM at the profile's setting, not the paper's 200x5, a "
        "block as tall as most of our frames",
        ((103, "give similar results in the quality of contour detection"),),
        sm_similar_on_stairs,
        _ALL,
    ),
    Claim(
        "sm_filters_clutter",
        "SM filters out image elements other than the object's contour, where other methods "
        "keep them",
        "SM's precision above Sobel's and Canny's on staircase and door at the strongest "
        "noise (the scenes hold no clutter; noise stands for it)",
        ((105, "filtering properties"),),
        sm_filters_clutter,
        _ALL,
    ),
    Claim(
        "blur_defeats_all",
        "Without clear contours (blurred images) no method is effective",
        f"the F1 of CSM, Sobel and Canny (the three methods of the paper's Figures 5 and 6) "
        f"below {INEFFECTIVE_F1:g} at the strongest blur of the profile, with 1-px tolerance "
        "(pixel-exact, even clean Sobel scores about that)",
        (
            (109, "none of the three methods is effective"),
            (258, "For blurred images, the problem of qualitatively determining contours"),
        ),
        blur_defeats_all,
        ("default", "tuned"),
    ),
    Claim(
        "large_gradients_effective",
        "All three known methods (YOLO, Sobel, Canny) are effective where intensity gradients "
        "are large",
        f"F1 of HED (our YOLO), Sobel and Canny >= {HIGH_SCORE:g} on each clean shape (steps "
        "of fixed, large contrast); the line follows the paper's naming of YOLO, Sobel and "
        "Canny as the known methods",
        ((256, "All three methods are effective when there are large gradients"),),
        large_gradients_effective,
        _ALL,
    ),
    Claim(
        "no_single_best",
        "No one method is the best choice in all conditions",
        "no method has the highest F1 on every scene and condition (clean and degraded)",
        ((210, "not possible to unambiguously choose any one method"),),
        no_single_best,
        _ALL,
    ),
    Claim(
        "csm_sometimes_best",
        "In some situations CSM is more effective than the other methods",
        "CSM's F1 above every other method's on at least one scene or condition",
        ((258, "in some situations, the method of combined submatrices is more effective"),),
        csm_sometimes_best,
        _ALL,
    ),
    Claim(
        "adjustable_advantage",
        "CSM's advantage is that its submatrix sizes and threshold can be adjusted for better "
        "contours",
        "the mean gain in F1 from default to tuned parameters (the same scenes, clean and at "
        "each degradation level, every evaluation seed) larger for CSM than for any other "
        "method",
        ((210, "ability to adjust the size of the submatrix and the threshold"),),
        adjustable_advantage,
        ("both",),
    ),
    Claim(
        "preadjusted_high",
        "Adjusted beforehand (a known route), CSM's sizes and threshold give high accuracy",
        f"tuned CSM's F1 >= {HIGH_SCORE:g} x the F1 ceiling of a 1-px detector under the "
        f"default (inner4) truth: {ONE_SIDED_F1['staircase']:.2f} on the staircase, "
        f"{ONE_SIDED_F1['door']:.2f} on the door",
        ((210, "high contour detection accuracy can be achieved by pre-adjusting"),),
        preadjusted_high,
        ("tuned",),
    ),
    Claim(
        "ga_converges",
        "The genetic algorithm usually converges in 30-50 generations",
        f"the GA's best fitness within {GA_CONVERGED_WITHIN:g} of its final value from a "
        f"generation in [{GA_GENERATIONS[0]}, {GA_GENERATIONS[1]}], and no further gain for "
        f"{GA_PLATEAU} generations",
        ((151, "30\u201350 generations to converge"),),
        ga_converges,
        ("optimizers",),
        source="optimizers",
    ),
    Claim(
        "ga_closer_to_image",
        "Optimisation brings the contours closer to the image",
        "cosine to the image of the GA's optimum above that of the best of its initial "
        "population (the optimised against a non-optimised setting, as the paper's Figure 4)",
        ((155, "the optimization brings the staircase contours closer to the original image"),),
        ga_closer_to_image,
        ("optimizers",),
        source="optimizers",
    ),
    Claim(
        "ga_recall_high_f1_low",
        "At the GA's optimum only recall is high; F1 is small",
        f"recall >= {GA_RECALL_HIGH:g} and F1 <= {GA_F1_LOW:g} of the optimum against the "
        "reference edges",
        ((163, "Only recall reaches high"), (178, "the F1-score, is small for this case")),
        ga_recall_high_f1_low,
        ("optimizers",),
        source="optimizers",
    ),
    Claim(
        "ga_takes_minutes",
        "The GA takes from several minutes to 1.5 h, too long for real time",
        "our GA run's wall time in [1 min, 1.5 h]",
        ((178, "from several minutes to 1.5 h"),),
        ga_takes_minutes,
        ("optimizers",),
        source="optimizers",
    ),
    Claim(
        "sobel_highest_f1",
        "Sobel has the highest F1 on all three shapes (Table 1; the text does not say so)",
        "Sobel's F1 above every other method's on each shape",
        ((236, "0.6647"), (241, "0.6645"), (246, "0.7488")),
        sobel_highest_f1,
        _ALL,
        kind="observation",
    ),
    Claim(
        "canny_precision_low",
        "Canny's precision is below 0.01 on all three shapes (Table 1; the text does not say so)",
        f"Canny's precision < {CANNY_PRECISION_MAX:g} on each shape",
        ((237, "0.0034"), (242, "0.0049"), (247, "0.0065")),
        canny_precision_low,
        _ALL,
        kind="observation",
    ),
    Claim(
        "canny_matlab_thresholds",
        "Our hypothesis: Canny's low precision in Table 1 comes from MATLAB's automatic "
        "thresholds, not from Canny",
        f"default Canny pixel precision < {MATLAB_DEFAULT_PRECISION_MAX:g} but tuned Canny "
        f"tolerance precision > {MATLAB_TUNED_PRECISION_MIN:g} (clean shapes)",
        ((237, "0.0034"),),
        canny_matlab_thresholds,
        ("both",),
        kind="observation",
    ),
)
