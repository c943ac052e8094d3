"""Ground truth: where people are (synthetic walkers or a dataset replay)."""
