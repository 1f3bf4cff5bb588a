# qbatch-traj: TUM RGB-D camera trajectories resampled with slerp (tools/qbatch-traj.c)
qbatch_traj = executable('qbatch-traj', 'qbatch-traj.c', 'outfile.c',
  dependencies : [qbatch_dep, m_dep], install : true)
