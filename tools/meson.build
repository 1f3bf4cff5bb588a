# tools/ is entered always: the tests use render_src and png_dep even where the tools are off
# (-Dtools=false, or qbatch as a subproject: meson_options.txt).

# the drawing module of qbatch-anim render (tools/render.h): meshes and bones into a PNG, written
# by libpng through outfile.c (in render_src: a target using it lists outfile.c no more), with
# png_dep and m_dep, built only where png_dep is found
png_dep = build_tools or build_tests ? dependency('libpng', required : false) : dependency('', required : false)
render_src = files('render.c', 'outfile.c')

if build_tools
  # qbatch-traj: TUM RGB-D camera trajectories resampled with slerp (tools/qbatch-traj.c), read
  # and written by tum.c (tools/tum.h, shared with the Python binding)
  qbatch_traj = executable('qbatch-traj', 'qbatch-traj.c', 'cli.c', 'tum.c', 'outfile.c',
    dependencies : [qbatch_dep, m_dep], install : true)
endif

# qbatch-anim: real characters through the asset layer (tools/qbatch-anim.c): info, sample,
# skin, render; built with assimp (the assets feature) and libpng
have_qbatch_anim = build_tools and have_assets and png_dep.found()
if have_qbatch_anim
  qbatch_anim = executable('qbatch-anim', 'qbatch-anim.c', 'cli.c', render_src,
    dependencies : [qbatch_dep, png_dep, m_dep], install : true)
endif
