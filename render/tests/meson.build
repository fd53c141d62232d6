# Renderer tests: rasterisation rules, exact counters, kernels, Mesa agreement.
render_test_dep = [render_dep, codec_dep]
testdata_inc = include_directories('../../tools')

foreach t : ['raster', 'counters', 'pixel']
  test(t, executable('test_render_' + t, 'test_' + t + '.c',
      dependencies : render_test_dep, include_directories : testdata_inc),
    suite : ['unit', 'render'], timeout : 120)
endforeach
