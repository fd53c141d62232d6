# Unit tests of the codec library (suite 'unit').
test_env = environment()
test_env.set('WSS_SOURCE_ROOT', meson.project_source_root())
if mesh_dir != ''
  test_env.set('WSS_MESH_DIR', mesh_dir)
endif

codec_unit_tests = {
  'mesh': files('test_mesh.c'),
  'shapes': files('test_shapes.c'),
  'loop': files('test_loop.c'),
  'frame': files('test_frame.c'),
  'layout': files('test_layout.c'),
  'decimate': files('test_decimate.c'),
  'metric': files('test_metric.c'),
  'encoder': files('test_encoder.c'),
  'floors': files('test_floors.c'),
  'unflip_last': files('test_unflip_last.c'),
  'remesh': files('test_remesh.c'),
  'entropy': files('test_entropy.c'),
  'stream': files('test_stream.c'),
  'stream_base': files('test_stream_base.c'),
  'schedule': files('test_schedule.c'),
  'base_draco': files('test_base_draco.c'),
  'adapt': files('test_adapt.c'),
  'adapt_quality': files('test_adapt_quality.c'),
  'alloc': files('test_alloc.c'),
}
# The embedded stream: round trips, truncations, regions, damage (unit), and
# hand-made streams that must be rejected (conformance).
test_stream_v1_exe = executable('test_stream_v1', files('test_stream_v1.c'),
  dependencies : [codec_dep])
test('stream-v1', test_stream_v1_exe, suite : 'unit', env : test_env, timeout : 300)
test('stream-v1-reject', test_stream_v1_exe, args : ['reject'], suite : 'conformance',
  env : test_env)

# A libFuzzer target of the decoder (clang only) and a short run of it from
# a seed corpus written at test time.
# The codec is compiled a second time for it, with coverage instrumentation
# and ASan + UBSan, so that the fuzzer sees the decoder's branches (not only
# the target's) and an out-of-bounds read stops the run.
if meson.get_compiler('c').get_id() == 'clang'
  fuzz_flags = ['-fsanitize=fuzzer-no-link,address,undefined', '-fno-sanitize-recover=all']
  codec_fuzz_lib = static_library('wsscodec_fuzz', codec_sources,
    link_whole : codec_adapters,
    include_directories : codec_inc,
    dependencies : [openmesh_dep, embree_dep, draco_dep, m_dep, md_dep],
    c_args : codec_cargs + fuzz_flags)
  fuzz_stream_exe = executable('fuzz_stream', files('fuzz_stream.c'),
    link_with : codec_fuzz_lib,
    include_directories : codec_inc,
    dependencies : [m_dep, md_dep, embree_dep, openmesh_dep, draco_dep],
    c_args : ['-fsanitize=fuzzer,address,undefined', '-fno-sanitize-recover=all'],
    link_args : ['-fsanitize=fuzzer,address,undefined'])
  test('fuzz-stream', find_program('sh'),
    args : [files('fuzz_stream.sh'), fuzz_stream_exe, test_stream_v1_exe, '20'],
    suite : 'conformance', timeout : 180)
endif

foreach name, src : codec_unit_tests
  exe = executable('test_' + name, src,
    dependencies : [codec_dep])
  test(name, exe, suite : 'unit', env : test_env, timeout : 900)
endforeach

# The public header compiles alone as strict C99 and C17.
foreach std : ['c99', 'c17']
  test('header-' + std, executable('test_header_' + std, files('test_header.c'),
      dependencies : [codec_dep], override_options : ['c_std=' + std], c_args : ['-pedantic']),
    suite : 'unit')
  test('header-adapt-' + std, executable('test_header_adapt_' + std, files('test_header_adapt.c'),
      dependencies : [codec_dep], override_options : ['c_std=' + std], c_args : ['-pedantic']),
    suite : 'unit')
endforeach

# Range decoder throughput, fast against reference (meson test --benchmark entropy).
benchmark('entropy', executable('bench_entropy', files('bench_entropy.c'),
    dependencies : [codec_dep]),
  timeout : 300)
