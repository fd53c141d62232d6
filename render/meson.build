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
  'mobile_setup.c', # mobile: per-object set-up (matrices to fixed point)
)

render_lib = static_library('wssrender', render_sources,
  include_directories : [render_inc, codec_inc],
  dependencies : [png_dep, m_dep])

render_dep = declare_dependency(link_with : render_lib,
  include_directories : [render_inc, codec_inc],
  dependencies : [png_dep, m_dep])

subdir('tests')
subdir('bench')
