"""PCE pairs in compiled batches: evaluation in float64 (evaluate) and step-by-step traces (trace)."""
