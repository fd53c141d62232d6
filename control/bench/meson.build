# control benchmarks: the model against measured frame times, the estimators'
# accuracy and overhead (release build, pinned to one core: see RESULTS.md).
bench_model = executable('bench_model', 'bench_model.c',
  dependencies : [control_dep], include_directories : control_test_inc)
benchmark('model-vs-measured', bench_model, args : ['--repeat', '9'],
  suite : ['control'], timeout : 1800)
benchmark('estimators', test_control_estimate, args : ['--bench', '--repeat', '7'],
  suite : ['control'], timeout : 1800)
bench_nearclip = executable('bench_nearclip', 'bench_nearclip.c',
  dependencies : [control_player_dep], include_directories : control_test_inc)
benchmark('near-plane-frames', bench_nearclip,
  args : [files('../../scenes/clip-sweep.scene'), '--repeat', '15'],
  suite : ['control'], timeout : 600)
# a wss-play run's frames recounted at its levels, for control/bench/replay.py
# (tools/play_objects.c loads the scene's objects as the player does)
bench_recount = executable('bench_recount', files('bench_recount.c',
    '../../tools/play_objects.c', '../../tools/common.c'),
  dependencies : [control_player_dep, md_dep, codec_dep],
  include_directories : control_test_inc,
  c_args : ['-DWSS_VERSION="' + meson.project_version() + '"'])
