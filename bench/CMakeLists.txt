# Google Benchmark programs: speed targets are measured here, never in unit tests.
