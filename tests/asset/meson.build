# Real asset files against an independent evaluator (tests/asset/asset_test.sh).
# asset-oracle: double precision, its own hierarchy walk, key search, slerp and skinning, with
# assimp for parsing only; asset-crosscheck: the same quantities in float through assimp's own
# matrix and quaternion helpers, the oracle's self-check. Neither uses qbatch.
# (tests/meson.build enters this directory only where assimp is found.)
asset_oracle = executable('asset-oracle', 'oracle.c', dependencies : [asset_assimp_dep, m_dep])
asset_crosscheck = executable('asset-crosscheck', 'crosscheck.c',
  dependencies : [asset_assimp_dep, m_dep])

# assimp's test models (Debian's assimp-testmodels); the driver skips (77) where they are missing
asset_models = '/usr/share/assimp/models'
asset_python = find_program('python3', required : false)
if asset_python.found()
  asset_env = {'PYTHON' : asset_python.full_path()}
  # the oracle against asset-crosscheck, compare.py against doctored outputs, what assimp
  # makes of make_bad.py's files (no qbatch-anim: '-')
  test('asset-oracle-selfcheck', find_program('sh'),
    args : [files('asset_test.sh'), '-', asset_oracle.full_path(), asset_models,
            asset_crosscheck.full_path()],
    depends : [asset_oracle, asset_crosscheck], env : asset_env, timeout : 120)
  # qbatch-anim (tools/, target qbatch_anim, built with the assets feature) against the
  # oracle: sample --interp slerp on every backend its --help lists, skin lbs and dqs, and
  # every bad file (exit 2, "FILE: message", no output left)
  if have_qbatch_anim
    test('asset-anim', find_program('sh'),
      args : [files('asset_test.sh'), qbatch_anim.full_path(), asset_oracle.full_path(),
              asset_models, asset_crosscheck.full_path()],
      depends : [qbatch_anim, asset_oracle, asset_crosscheck], env : asset_env, timeout : 300)
  endif
endif
