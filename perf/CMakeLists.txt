# benchmarks: coming
