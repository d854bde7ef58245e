# Benchmarks (measure, never assert). See docs/benchmarks.md.
