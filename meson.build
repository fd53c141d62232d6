project('wss', ['c', 'cpp'],
  version : '0.1.0',
  license : 'BSD-2-Clause',
  meson_version : '>= 1.0',
  default_options : [
    'c_std=c17',
    'cpp_std=c++17',
    'warning_level=2',
    'werror=true',
    'buildtype=debugoptimized',
  ])

cc = meson.get_compiler('c')
cxx = meson.get_compiler('cpp')
m_dep = cc.find_library('m', required : false)

# External parts. Each optional one switches off only the feature that needs it.
openmesh_dep = dependency('openmesh', required : true)
opensubdiv_dep = dependency('OpenSubdiv', method : 'cmake', modules : ['OpenSubdiv::osdCPU'],
  required : false)
if not opensubdiv_dep.found()
  osd_lib = cxx.find_library('osdCPU', required : false)
  if osd_lib.found() and cxx.has_header('opensubdiv/far/topologyRefiner.h')
    opensubdiv_dep = osd_lib
  endif
endif
draco_dep = dependency('draco', required : false)
embree_dep = cc.find_library('embree3', required : false,
  has_headers : ['embree3/rtcore.h'])
png_dep = dependency('libpng', required : false)
sdl2_dep = dependency('sdl2', required : false)
osmesa_dep = dependency('osmesa', required : false)
md_dep = dependency('libmd', required : true)
threads_dep = dependency('threads')

summary({
  'OpenMesh (mesh I/O, decimation)' : openmesh_dep.found(),
  'OpenSubdiv (synthesis reference)' : opensubdiv_dep.found(),
  'Draco (base mesh coding)' : draco_dep.found(),
  'Embree (remeshing, metric)' : embree_dep.found(),
  'libpng (image output)' : png_dep.found(),
  'SDL2 (viewer window)' : sdl2_dep.found(),
  'OSMesa (reference renderer)' : osmesa_dep.found(),
  'libmd (md5 checksums)' : md_dep.found(),
}, section : 'Dependencies', bool_yn : true)

if not opensubdiv_dep.found()
  message('OpenSubdiv not found: the synthesis conformance tests and benchmark are off')
endif
if not osmesa_dep.found()
  message('OSMesa not found: the renderer agreement tests and benchmark are off')
endif

mesh_dir = get_option('mesh_dir')

subdir('codec')
subdir('render')
subdir('control')
subdir('codec/bench/adapt')  # needs the renderer and the model
subdir('tools')
subdir('conformance')
subdir('scenes')
