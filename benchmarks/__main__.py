from benchmarks.cli import console

console()
