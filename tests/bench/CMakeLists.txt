# flocke-bench: Google Benchmark binary. It measures, it never asserts timings.
