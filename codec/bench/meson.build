# Benchmarks of the codec (meson test --benchmark).
benchmark('encoder-fidelity',
  executable('bench_encoder', files('bench_encoder.c'), dependencies : [codec_dep]),
  timeout : 1800)
# Rate and distortion of byte prefixes of the embedded stream (run by hand with
# a mesh and a stream; the figures are in RESULTS.md).
bench_stream_exe = executable('bench_stream', files('bench_stream.c'), dependencies : [codec_dep])
