# The command-line tools: thin programs over the libraries.

tools_common = static_library('wsstools', files('common.c'),
  dependencies : [codec_dep])
tools_dep = declare_dependency(link_with : tools_common,
  include_directories : include_directories('.'), dependencies : [codec_dep])

wss_subdivide_exe = executable('wss-subdivide', files('wss-subdivide.c'),
  dependencies : [tools_dep], install : true)

# ---- renderer tools (render/ owns these sources' behaviour)
if render_dep.found()
  wss_render_exe = executable('wss-render', files('wss-render.c'),
    dependencies : [tools_dep, render_dep], install : true)
  test('wss-render-profiles', find_program('sh'),
    args : [files('../render/tests/tool_mobile.sh'), wss_render_exe],
    suite : ['unit', 'render'], timeout : 120)
endif

executable('wss-metric', files('wss-metric.c'),
  dependencies : [tools_dep], install : true)

# ---- stream tools
wss_encode_exe = executable('wss-encode', files('wss-encode.c'),
  dependencies : [tools_dep], install : true)
wss_decode_exe = executable('wss-decode', files('wss-decode.c'),
  dependencies : [tools_dep], install : true)
wss_info_exe = executable('wss-info', files('wss-info.c'),
  dependencies : [tools_dep], install : true)
stream_helper_exe = executable('stream_helper', files('tests/stream_helper.c'),
  dependencies : [tools_dep])
test('tools', find_program('tests/test_tools.sh'),
  args : [wss_encode_exe, wss_decode_exe, wss_info_exe, wss_subdivide_exe, stream_helper_exe],
  suite : 'unit', timeout : 120)

if render_dep.found()
  test('wss-render-stream', find_program('tests/test_render_stream.sh'),
    args : [wss_encode_exe, wss_decode_exe, wss_render_exe],
    suite : ['unit', 'render'], timeout : 120)
endif

# ---- rendering-time model tools (control/ owns these sources' behaviour)
if render_dep.found() and is_variable('control_dep')
  wss_calibrate_exe = executable('wss-calibrate', files('wss-calibrate.c'),
    dependencies : [tools_dep, control_dep], install : true)
endif

# ---- the player (control/wss_player.h: scenes, controllers)
if render_dep.found() and is_variable('control_player_dep')
  play_cargs = ['-DWSS_VERSION="' + meson.project_version() + '"',
    '-DWSS_SCENE_SRC_DIR="' + (meson.project_source_root() / 'scenes') + '"',
    '-DWSS_SCENE_INSTALL_DIR="' + (get_option('prefix') / get_option('datadir') / 'wss' / 'scenes') + '"']
  if sdl2_dep.found()
    play_cargs += ['-DWSS_HAVE_SDL2=1']
  endif
  wss_play_exe = executable('wss-play', files('wss-play.c', 'play_args.c', 'play_objects.c',
      'play_adapt.c'),
    dependencies : [tools_dep, control_player_dep, control_adapt_dep, sdl2_dep, md_dep],
    c_args : play_cargs, install : true)
endif
if is_variable('wss_play_exe')
  # the player's non-uniform path (play_adapt.c) on its own
  test('play-adapt', executable('test_play_adapt', files('tests/test_play_adapt.c',
      'play_adapt.c'), dependencies : [control_adapt_dep]),
    suite : 'unit', timeout : 60)
  test('play-stats', find_program('tests/test_play_stats.sh'),
    args : [meson.current_source_dir() / 'play-stats.py'], suite : 'unit', timeout : 60)
  test('play-hindsight', find_program('tests/test_play_hindsight.sh'),
    args : [meson.current_source_dir() / 'play-hindsight.py',
            meson.current_source_dir() / 'tests' / 'play_hindsight_stub.py'],
    suite : 'unit', timeout : 60)
  test('wss-play', find_program('tests/test_play.sh'),
    args : [wss_play_exe, meson.current_source_dir() / 'tests'],
    suite : 'unit', timeout : 240)
endif
