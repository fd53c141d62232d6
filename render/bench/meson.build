# Renderer benchmark: frame times against OSMesa (llvmpipe, softpipe) in one run.
bench_render = executable('bench_render', 'bench_render.c',
  dependencies : [render_dep, codec_dep, mesa_ref_dep],
  include_directories : include_directories('../../tools'))
benchmark('render-vs-mesa', bench_render, args : ['--repeat', '15'],
  suite : ['render'], timeout : 1200)
