# control benchmarks
