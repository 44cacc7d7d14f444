"""FINDFG (exact, with and without Case (b)) and the dense float baseline, with the
output-sensitive dominance-pair reporting they run on."""
