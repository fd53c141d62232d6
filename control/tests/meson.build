# control tests: fits, the model and profiles, the estimators against the counters.
control_test_inc = include_directories('../../tools')

test_control_estimate = executable('test_control_estimate', 'test_estimate.c',
  dependencies : [control_dep], include_directories : control_test_inc)
test('estimate', test_control_estimate,
  suite : ['unit', 'control'], timeout : 600)

test('estimate-near', executable('test_control_estimate_near', 'test_estimate_near.c',
    dependencies : [control_dep], include_directories : control_test_inc),
  suite : ['unit', 'control'], timeout : 60)

test('estimate-inside', executable('test_control_estimate_inside',
    'test_estimate_inside.c', dependencies : [control_dep]),
  suite : ['unit', 'control'], timeout : 60)

test('model', executable('test_control_model', 'test_model.c',
    dependencies : [control_dep]),
  suite : ['unit', 'control'], timeout : 60)

test('calibrate-shapes', executable('test_control_calibrate_shapes',
    'test_calibrate_shapes.c', dependencies : [control_dep]),
  suite : ['unit', 'control'], timeout : 60)

test('estimator-isolation', find_program('sh'),
  args : [files('estimator_isolation.sh'), control_estimate_lib],
  suite : ['unit', 'control'], timeout : 60)

test('player', executable('test_control_player', 'test_player.c',
    dependencies : [control_player_dep]),
  suite : ['unit', 'control'], timeout : 60)

foreach std : ['c99', 'c17']
  test('player-header-' + std, executable('test_player_header_' + std,
      files('test_player_header.c'), dependencies : [control_player_dep],
      override_options : ['c_std=' + std], c_args : ['-pedantic']),
    suite : 'unit')
endforeach
test('model-online', executable('test_control_model_online', 'test_model_online.c',
    dependencies : [control_dep]),
  suite : ['unit', 'control'], timeout : 60)

test('adapt-control', executable('test_adapt_control', 'test_adapt_control.c',
    dependencies : [control_adapt_dep]),
  suite : ['unit', 'control'], timeout : 60)

foreach std : ['c99', 'c17']
  test('adapt-control-header-' + std, executable('test_adapt_control_header_' + std,
      files('test_adapt_control_header.c'), dependencies : [control_adapt_dep],
      override_options : ['c_std=' + std], c_args : ['-pedantic']),
    suite : 'unit')
endforeach
