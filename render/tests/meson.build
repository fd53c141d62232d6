# Renderer tests: rasterisation rules, exact counters, kernels, Mesa agreement.
render_test_dep = [render_dep, codec_dep]
testdata_inc = include_directories('../../tools')

foreach t : ['header', 'raster', 'counters', 'pixel']
  test(t, executable('test_render_' + t, 'test_' + t + '.c',
      dependencies : render_test_dep, include_directories : testdata_inc),
    suite : ['unit', 'render'], timeout : 120)
endforeach

# The OSMesa reference renderer (an adapter that reports failure without OSMesa).
mesa_cargs = osmesa_dep.found() ? ['-DWSS_HAVE_OSMESA=1'] : []
mesa_ref_lib = static_library('wssmesaref', 'mesa_ref.c',
  dependencies : [render_dep, osmesa_dep], c_args : mesa_cargs)
mesa_ref_dep = declare_dependency(link_with : mesa_ref_lib,
  include_directories : include_directories('.'), dependencies : [osmesa_dep])

# Mobile against desktop on real meshes (skips without the mesh cache).
test('mobile', executable('test_render_mobile', 'test_mobile.c',
    dependencies : render_test_dep, include_directories : testdata_inc),
  suite : ['unit', 'render'], timeout : 300)

test('mesa', executable('test_render_mesa', 'test_mesa.c',
    dependencies : render_test_dep + [mesa_ref_dep], include_directories : testdata_inc),
  suite : ['conformance', 'render'], timeout : 300,
  env : ['LSAN_OPTIONS=print_suppressions=0:suppressions=' +
         meson.current_source_dir() / 'lsan.supp'])
