# The command-line tools: thin programs over the libraries.

tools_common = static_library('wsstools', files('common.c'),
  dependencies : [codec_dep])
tools_dep = declare_dependency(link_with : tools_common,
  include_directories : include_directories('.'), dependencies : [codec_dep])

executable('wss-subdivide', files('wss-subdivide.c'),
  dependencies : [tools_dep], install : true)

# ---- renderer tools (render/ owns these sources' behaviour)
if render_dep.found()
  executable('wss-render', files('wss-render.c'),
    dependencies : [tools_dep, render_dep], install : true)
endif

executable('wss-metric', files('wss-metric.c'),
  dependencies : [tools_dep], install : true)
