# render: the built-in software renderer (desktop and mobile pipelines).
render_dep = dependency('', required : false)
