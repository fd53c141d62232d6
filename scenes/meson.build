# The shipped scenes: installed with the tools and copied into the build tree,
# so that wss-play finds them by name from either.
scene_files = ['figure7.scene', 'house.scene', 'clip-sweep.scene']
foreach s : scene_files
  configure_file(input : s, output : s, copy : true)
endforeach
install_data(scene_files, install_dir : get_option('datadir') / 'wss' / 'scenes')
