# control: the rendering-time model, calibration and the estimators.

control_inc = include_directories('.')

# Profiles record the build they were measured with; the cache is keyed by it.
control_build_id = '@0@-@1@/@2@/O@3@/sanitize=@4@/wss-@5@'.format(cc.get_id(),
  cc.version(), get_option('buildtype'), get_option('optimization'),
  get_option('b_sanitize'), meson.project_version())

# The estimators are a library of their own, so that a test can show from its
# object file that they call nothing of the renderer (no draw, no counters).
control_estimate_lib = static_library('wssestimate', files('estimate.c'),
  include_directories : [control_inc, render_inc, codec_inc],
  dependencies : [m_dep])

control_lib = static_library('wsscontrol', files(
    'model.c',      # Equation 1: one object, a frame of several
    'model_online.c', # its constants refined after each drawn frame
    'fit.c',        # robust weighted least squares, medians
    'profile.c',    # device profile file, the per-host, per-build cache
    'calibrate.c',  # section 4.3's runs on the built-in renderer, the drift check
  ),
  include_directories : [control_inc],
  link_whole : control_estimate_lib,
  c_args : ['-DWSS_BUILD_ID="' + control_build_id + '"'],
  dependencies : [render_dep, codec_dep, m_dep])

control_dep = declare_dependency(link_with : control_lib,
  include_directories : control_inc,
  dependencies : [render_dep, codec_dep, m_dep])

# The player's part: scenes and the frame controllers (wss_player.h).
control_player_lib = static_library('wssplayer', files(
    'scene.c',       # the scene format, camera path, object placement
    'controller.c',  # predictive (knapsack), reactive and fixed controllers
  ),
  include_directories : [control_inc],
  dependencies : [render_dep, codec_dep, m_dep])

control_player_dep = declare_dependency(link_with : control_player_lib,
  include_directories : control_inc,
  dependencies : [control_dep])

# Non-uniform operating points (codec/wss_adapt.h) as the controller's options.
control_adapt_lib = static_library('wssadaptcontrol', files('adapt_control.c'),
  include_directories : [control_inc],
  dependencies : [render_dep, codec_dep, m_dep])

control_adapt_dep = declare_dependency(link_with : control_adapt_lib,
  include_directories : control_inc,
  dependencies : [control_player_dep])

subdir('tests')
subdir('bench')
