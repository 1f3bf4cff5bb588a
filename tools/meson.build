# qbatch-traj: TUM RGB-D camera trajectories resampled with slerp (tools/qbatch-traj.c)
qbatch_traj = executable('qbatch-traj', 'qbatch-traj.c', 'outfile.c',
  dependencies : [qbatch_dep, m_dep], install : true)

# the drawing module of qbatch-anim render (tools/render.h): meshes and bones into a PNG, written
# by libpng through outfile.c (in render_src: a target using it lists outfile.c no more), with
# png_dep and m_dep, built only where png_dep is found
png_dep = dependency('libpng', required : false)
render_src = files('render.c', 'outfile.c')

# qbatch-anim: real characters through the asset layer (tools/qbatch-anim.c): info, sample,
# skin, render; built with assimp (the assets feature) and libpng
have_qbatch_anim = have_assets and png_dep.found()
if have_qbatch_anim
  qbatch_anim = executable('qbatch-anim', 'qbatch-anim.c', render_src,
    dependencies : [qbatch_dep, png_dep, m_dep], install : true)
endif
