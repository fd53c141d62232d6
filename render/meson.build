# render: the built-in software renderer (desktop and mobile pipelines).

render_inc = include_directories('.')

render_sources = files(
  'context.c',      # settings, framebuffer, frames, the draw call
  'camera.c',       # --view convention, matrices
  'transform.c',    # desktop: modelview-projection and clip codes (TMP)
  'light.c',        # desktop: lighting and viewport mapping (TL, TVL)
  'clip.c',         # desktop: homogeneous 6-plane clipping (Vc, Fc)
  'cull_setup.c',   # desktop: trivial accept/reject, culling (TRF)
  'raster.c',       # desktop: edge set-up and spans (TRS)
  'pixel.c',        # desktop: depth test, shading, write (TRP)
  'texture.c',      # textures and the textured span
  'png.c',          # libpng reading and writing
  'mobile_setup.c', # mobile: per-object set-up (matrices to fixed point), stage timing
)

# The mobile profile's per-vertex, per-triangle and per-pixel files: on x86-64
# the compiler is told to use general-purpose registers only, so any float
# (x87, SSE) code in them is a compile error, not a silent slow-down.
mobile_int_sources = files(
  'mobile_vertex.c', # transform, codes, intensity lighting, projection
  'mobile_clip.c',   # near-plane (and guard-band) clipping, culling
  'mobile_raster.c', # edges, planes, spans, depth test, texels
)
mobile_int_cargs = []
if host_machine.cpu_family() == 'x86_64' and cc.has_argument('-mgeneral-regs-only')
  mobile_int_cargs = ['-mgeneral-regs-only']
endif
render_mobile_int = static_library('wssrendermobileint', mobile_int_sources,
  include_directories : [render_inc, codec_inc], c_args : mobile_int_cargs)

render_lib = static_library('wssrender', render_sources,
  include_directories : [render_inc, codec_inc],
  objects : render_mobile_int.extract_all_objects(recursive : false),
  dependencies : [png_dep, m_dep])

render_dep = declare_dependency(link_with : render_lib,
  include_directories : [render_inc, codec_inc],
  dependencies : [png_dep, m_dep])

subdir('tests')
subdir('bench')
