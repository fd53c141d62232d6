# Benchmarks of the codec (meson test --benchmark).
benchmark('encoder-fidelity',
  executable('bench_encoder', files('bench_encoder.c'), dependencies : [codec_dep]),
  timeout : 1800)
# The base mesh's error curve and the bounded default base.
benchmark('base-curve',
  executable('bench_base', files('bench_base.c'), dependencies : [codec_dep]),
  timeout : 1800)
