# The adaptation benchmark draws what it selects, so it is declared after the
# renderer and the model (the codec itself knows neither).
if is_variable('control_dep')
  benchmark('adapt',
    executable('bench_adapt', files('../bench_adapt.c'), dependencies : [codec_dep, control_dep]),
    args : ['--out', meson.project_build_root()], timeout : 1800)
endif

# the equal-time statistics of play-quality.sh's frames, on made-up data
test('play-quality-paired', find_program('python3'),
  args : [files('test_play_quality_paired.py')], suite : 'unit')

# the runs' accuracy and repeatability from their CSVs, on made-up runs
test('play-quality-accuracy', find_program('python3'),
  args : [files('test_play_quality_accuracy.py')], suite : 'unit')
