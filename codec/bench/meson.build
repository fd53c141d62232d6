# Benchmarks of the codec (meson test --benchmark).
benchmark('encoder-fidelity',
  executable('bench_encoder', files('bench_encoder.c'), dependencies : [codec_dep]),
  timeout : 1800)
# Rate and distortion of byte prefixes of the embedded stream (run by hand with
# a mesh and a stream; the figures are in RESULTS.md).
bench_stream_exe = executable('bench_stream', files('bench_stream.c'), dependencies : [codec_dep])

# Rate-distortion and decoding time against Draco on the real meshes; CSV,
# charts and a summary under BUILD/rd. Options through --test-args, e.g.
# meson test -C BUILD --benchmark rd-vs-draco --test-args='--quick --meshes bunny00'.
if draco_dep.found() and embree_dep.found()
  bench_rd_exe = executable('bench_rd', files('bench_rd.c', 'rd_report.c', 'rd_draco.cpp'),
    dependencies : [codec_dep, draco_dep, md_dep],
    c_args : ['-DWSS_RD_OUT_DIR="' + (meson.project_build_root() / 'rd') + '"',
              '-DWSS_CODEC_LIB="' + codec_lib.full_path() + '"'])
  benchmark('rd-vs-draco', bench_rd_exe, timeout : 3600)
  test('bench-rd-summary', bench_rd_exe, args : ['--self-test'], suite : 'unit')
endif
# The base mesh's error curve and the bounded default base.
benchmark('base-curve',
  executable('bench_base', files('bench_base.c'), dependencies : [codec_dep]),
  timeout : 1800)
