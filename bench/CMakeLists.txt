# micro-benchmarks come with the performance work
