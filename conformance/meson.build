# conformance: synthesis held against OpenSubdiv, bit-exactness checksums.

conf_env = environment()
if mesh_dir != ''
  conf_env.set('WSS_MESH_DIR', mesh_dir)
endif

vectors_lib = static_library('wssvectors', files('vectors.c'), dependencies : [codec_dep])
vectors_dep = declare_dependency(link_with : vectors_lib,
  include_directories : include_directories('.'), dependencies : [codec_dep])

if opensubdiv_dep.found()
  osd_ref_lib = static_library('wssosdref', files('osd_ref.cpp'),
    dependencies : [opensubdiv_dep])
  osd_ref_dep = declare_dependency(link_with : osd_ref_lib,
    include_directories : include_directories('.'), dependencies : [opensubdiv_dep])
  test('synthesis-vs-opensubdiv',
    executable('test_osd', files('test_osd.c'),
      dependencies : [codec_dep, osd_ref_dep, tools_dep]),
    suite : 'conformance', env : conf_env, timeout : 600)
endif

make_vectors = executable('make_vectors', files('make_vectors.c'),
  dependencies : [vectors_dep, tools_dep])
test('synthesis-md5',
  executable('test_synthesis_md5', files('test_synthesis_md5.c'), dependencies : [vectors_dep]),
  args : [meson.current_source_dir() / 'vectors'],
  suite : 'conformance')

if opensubdiv_dep.found()
  benchmark('synthesis-vs-opensubdiv',
    executable('bench_synthesis', files('bench_synthesis.c'),
      dependencies : [vectors_dep, osd_ref_dep]),
    args : [meson.current_source_dir() / 'vectors', '21'],
    timeout : 600)
endif

# Streams of the embedded format and the md5s of their decodes at several
# operating points (full, a level, a byte prefix, a layer, a region set).
test('stream-md5',
  executable('test_stream_md5', files('test_stream_md5.c'), dependencies : [codec_dep]),
  args : [meson.current_source_dir() / 'vectors'],
  suite : 'conformance')
