# Benchmarks of the codec (meson test --benchmark).
benchmark('encoder-fidelity',
  executable('bench_encoder', files('bench_encoder.c'), dependencies : [codec_dep]),
  timeout : 1800)
