# benchmarks added later
