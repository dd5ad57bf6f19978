# umbra-mpi (tools/mpi/) against umbra render, under mpirun: only in a build
# configured with -DUMBRA_MPI=ON (scripts/setup-mpi.sh, .ci/run), so that
# the default suite stays as it is; label mpi (ctest -L mpi).
if(UMBRA_HAVE_MPI AND UMBRA_MPI STREQUAL "ON")
  set(mpi_dir ${CMAKE_CURRENT_SOURCE_DIR}/mpi)
  set(mpi_out ${CMAKE_CURRENT_BINARY_DIR}/mpi_out)
  # Every case: --ert 1 (early termination acts within each brick, so
  # only without it is the composite the single image up to rounding),
  # one thread per rank (the ranks share the machine's cores), a view off
  # every axis so that rays cross bricks in every direction.
  set(mpi_common --size 160x160 --threads 1 --ert 1)
  set(mpi_cases
    "bonsai|${UMBRA_SHARED_DATA}/bonsai/bonsai.vti|--view~30,20"
    "engine|${UMBRA_SHARED_DATA}/engine/engine.vti|--view~-40,35~--perspective~35"
    "engineopts|${UMBRA_SHARED_DATA}/engine/engine.vti|--view~35,25~--clip~1,0.3,0.2,140~--gradient-opacity~0,0,20,1~--shading~phase~--jitter~off"
    "aorta|${UMBRA_SHARED_DATA}/totalseg_aorta_ct/ct_cropped.nii.gz|--tf~ct-bone~--view~120,-25"
    "headsq|${UMBRA_SHARED_DATA}/headsq_quarter/quarter.nhdr|--view~200,15~--shading~hybrid"
    "hydrogen|${UMBRA_SHARED_DATA}/hydrogen/hydrogen.vti|--view~75,50~--zoom~1.4")
  # Raw-encoded copies (umbra convert's NRRD, raw encoding, MetaImage
  # headers over it, the CT's NIfTI uncompressed), which each rank reads
  # row by row, only its brick.
  add_test(NAME mpi_make_raw COMMAND sh -c "sh ${mpi_dir}/make_raw_case.sh $<TARGET_FILE:umbra_tool> ${UMBRA_SHARED_DATA}/engine/engine.vti ${mpi_out}/raw engine && sh ${mpi_dir}/make_raw_case.sh $<TARGET_FILE:umbra_tool> ${UMBRA_SHARED_DATA}/totalseg_aorta_ct/ct_cropped.nii.gz ${mpi_out}/raw aorta && gzip -dc ${UMBRA_SHARED_DATA}/totalseg_aorta_ct/ct_cropped.nii.gz > ${mpi_out}/raw/aorta.nii")
  set_tests_properties(mpi_make_raw PROPERTIES FIXTURES_SETUP mpi_raw LABELS mpi)
  # A 3 x 3 x 3 headerless raw volume: with 8 ranks, bricks of one voxel's
  # span and ghosts clamped on every side.
  add_test(NAME mpi_make_tiny COMMAND ${Python3_EXECUTABLE} -c
           "import os; os.makedirs('${mpi_out}/raw', exist_ok=True); open('${mpi_out}/raw/tiny.raw', 'wb').write(bytes(range(0, 243, 9)))")
  set_tests_properties(mpi_make_tiny PROPERTIES FIXTURES_SETUP mpi_raw LABELS mpi)
  # Gzip-encoded NRRD copies (attached, and detached .nhdr with .raw.gz),
  # whose bricks each rank inflates as a stream (src/io/inflate_box.c).
  add_test(NAME mpi_make_gz COMMAND sh -c "${Python3_EXECUTABLE} ${mpi_dir}/make_gz_case.py copy ${mpi_out}/raw/engine.nrrd ${mpi_out}/gz engine && ${Python3_EXECUTABLE} ${mpi_dir}/make_gz_case.py copy ${mpi_out}/raw/aorta.nrrd ${mpi_out}/gz aorta")
  set_tests_properties(mpi_make_gz PROPERTIES FIXTURES_SETUP mpi_gz FIXTURES_REQUIRED mpi_raw LABELS mpi)
  list(APPEND mpi_cases
    "gznrrdengine|${mpi_out}/gz/engine.nrrd|--view~-40,35~--perspective~35"
    "gznhdraorta|${mpi_out}/gz/aorta.nhdr|--tf~ct-bone~--view~-60,40"
    "zrawfrog|${UMBRA_SHARED_DATA}/frogtissue/frogtissue.mhd|--view~30,20~--zoom~1.2")
  list(APPEND mpi_cases
    "rawengine|${mpi_out}/raw/engine.mhd|--view~-40,35"
    "rawaorta|${mpi_out}/raw/aorta.mhd|--tf~ct-bone~--view~120,-25"
    "nrrdaorta|${mpi_out}/raw/aorta.nrrd|--tf~ct-bone~--view~-60,40~--perspective~30"
    "niiaorta|${mpi_out}/raw/aorta.nii|--tf~ct-bone~--view~anterior"
    "rawtiny|${mpi_out}/raw/tiny.raw|--raw~3,3,3,uint8~--view~30,20~--zoom~0.8")
  foreach(case ${mpi_cases})
    string(REPLACE "~" ";" case "${case}")   # the options' separator: a list's ; would split the cases
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 input)
    list(SUBLIST parts 2 -1 opts)
    set(nps 1 2 3 4)
    if(name STREQUAL "bonsai" OR name STREQUAL "rawtiny")
      list(APPEND nps 8)
    endif()
    add_test(NAME mpi_ref_${name} COMMAND sh ${mpi_dir}/run_compare.sh $<TARGET_FILE:umbra_tool> $<TARGET_FILE:umbra_mpi>
             ref ${input} ${mpi_out}/${name} ${mpi_common} ${opts})
    set_tests_properties(mpi_ref_${name} PROPERTIES FIXTURES_SETUP mpi_${name} LABELS mpi TIMEOUT ${UMBRA_TEST_TIMEOUT})
    if(name MATCHES "^(raw|nrrd|nii)")
      set_tests_properties(mpi_ref_${name} PROPERTIES FIXTURES_REQUIRED mpi_raw)
    endif()
    if(name MATCHES "^gz")
      set_tests_properties(mpi_ref_${name} PROPERTIES FIXTURES_REQUIRED "mpi_raw;mpi_gz")
    endif()
    foreach(np ${nps})
      add_test(NAME mpi_${name}_np${np} COMMAND sh ${mpi_dir}/run_compare.sh $<TARGET_FILE:umbra_tool> $<TARGET_FILE:umbra_mpi>
               ${np} ${input} ${mpi_out}/${name} ${mpi_common} ${opts})
      set_tests_properties(mpi_${name}_np${np} PROPERTIES FIXTURES_REQUIRED mpi_${name} LABELS mpi
                           TIMEOUT ${UMBRA_TEST_TIMEOUT})
    endforeach()
  endforeach()
  # --shadows lightvolume: the light grid swept across the ranks (exchange.c)
  # against umbra render's lightvolume image. Lights along each axis both
  # ways and diagonals, so that the sweep runs along every axis in both
  # directions and crosses the bricks' faces of every orientation; grid
  # scales 1 and 0.5 (its nodes then not on voxels); a float volume, an
  # anisotropic CT, a CT read row by row, the engine with clipping,
  # gradient opacity, chromatic light and a perspective camera. Cases:
  # name|ranks (a comma list)|input|options.
  set(mpi_lv_cases
    "lvbonsai|1,2,3,4,8|${UMBRA_SHARED_DATA}/bonsai/bonsai.vti|--view~30,20"
    "lvbonsai_half|2,4,8|${UMBRA_SHARED_DATA}/bonsai/bonsai.vti|--view~-50,30~--light-grid-scale~0.5~--light-dir~-1,1,-1"
    "lvhydrogen_px|1,2,3,4|${UMBRA_SHARED_DATA}/hydrogen/hydrogen.vti|--view~30,20~--light-dir~1,0,0"
    "lvhydrogen_nx|2,3,4|${UMBRA_SHARED_DATA}/hydrogen/hydrogen.vti|--view~30,20~--light-dir~-1,0,0"
    "lvhydrogen_py|2,3,4|${UMBRA_SHARED_DATA}/hydrogen/hydrogen.vti|--view~30,20~--light-dir~0,1,0"
    "lvhydrogen_ny|2,3,4|${UMBRA_SHARED_DATA}/hydrogen/hydrogen.vti|--view~30,20~--light-dir~0,-1,0~--light-grid-scale~0.5"
    "lvhydrogen_pz|2,3,4,8|${UMBRA_SHARED_DATA}/hydrogen/hydrogen.vti|--view~30,20~--light-dir~0,0,1"
    "lvhydrogen_nz|2,3,4|${UMBRA_SHARED_DATA}/hydrogen/hydrogen.vti|--view~30,20~--light-dir~0,0,-1~--light-grid-scale~0.5"
    "lvheadsq|1,2,3,4|${UMBRA_SHARED_DATA}/headsq_quarter/quarter.nhdr|--view~200,15~--shading~hybrid~--light-dir~0.3,-0.4,1"
    "lvheadsq_half|2,4,8|${UMBRA_SHARED_DATA}/headsq_quarter/quarter.nhdr|--view~200,15~--light-grid-scale~0.5~--light-dir~1,0,0"
    "lvrawaorta|1,2,3,4|${mpi_out}/raw/aorta.mhd|--tf~ct-bone~--view~120,-25~--light-dir~0,0,-1"
    "lvengine|3,4|${UMBRA_SHARED_DATA}/engine/engine.vti|--view~-40,35~--perspective~35~--clip~1,0.3,0.2,140~--gradient-opacity~0,0,20,1~--chromatic~--step~0.25~--light-dir~-1,0.3,0.2"
    "lvgzaorta|2,4|${mpi_out}/gz/aorta.nrrd|--tf~ct-bone~--view~120,-25~--light-dir~0.5,-1,0.3"
    "lvtiny|2,8|${mpi_out}/raw/tiny.raw|--raw~3,3,3,uint8~--view~30,20~--zoom~0.8")
  foreach(case ${mpi_lv_cases})
    string(REPLACE "~" ";" case "${case}")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 nps)
    list(GET parts 2 input)
    list(SUBLIST parts 3 -1 opts)
    string(REPLACE "," ";" nps "${nps}")
    add_test(NAME mpi_ref_${name} COMMAND sh ${mpi_dir}/run_compare.sh $<TARGET_FILE:umbra_tool> $<TARGET_FILE:umbra_mpi>
             ref ${input} ${mpi_out}/${name} ${mpi_common} --shadows lightvolume ${opts})
    set_tests_properties(mpi_ref_${name} PROPERTIES FIXTURES_SETUP mpi_${name} LABELS mpi TIMEOUT ${UMBRA_TEST_TIMEOUT})
    if(name MATCHES "^lv(raw|tiny)")
      set_tests_properties(mpi_ref_${name} PROPERTIES FIXTURES_REQUIRED mpi_raw)
    endif()
    if(name MATCHES "^lvgz")
      set_tests_properties(mpi_ref_${name} PROPERTIES FIXTURES_REQUIRED "mpi_raw;mpi_gz")
    endif()
    foreach(np ${nps})
      add_test(NAME mpi_${name}_np${np} COMMAND sh ${mpi_dir}/run_compare.sh $<TARGET_FILE:umbra_tool> $<TARGET_FILE:umbra_mpi>
               ${np} ${input} ${mpi_out}/${name} ${mpi_common} --shadows lightvolume ${opts})
      set_tests_properties(mpi_${name}_np${np} PROPERTIES FIXTURES_REQUIRED mpi_${name} LABELS mpi
                           TIMEOUT ${UMBRA_TEST_TIMEOUT})
    endforeach()
  endforeach()
  # A rank's memory: its brick, not the volume (256^3 uint16, 4 ranks).
  add_test(NAME mpi_memory COMMAND sh ${mpi_dir}/test_memory.sh $<TARGET_FILE:umbra_tool> $<TARGET_FILE:umbra_mpi>
           ${mpi_out}/memory)
  set_tests_properties(mpi_memory PROPERTIES LABELS mpi TIMEOUT ${UMBRA_TEST_TIMEOUT})
  # The brick renders' vector code against their scalar code, byte for byte.
  add_test(NAME mpi_simd_twin COMMAND sh ${mpi_dir}/simd_twin.sh $<TARGET_FILE:umbra_mpi> ${UMBRA_SHARED_DATA}
           ${mpi_out}/simd_twin)
  set_tests_properties(mpi_simd_twin PROPERTIES LABELS mpi TIMEOUT ${UMBRA_TEST_TIMEOUT})
  # Per-rank peak RSS of a streamed gzip brick: below the volume's bytes.
  add_test(NAME mpi_gz_memory COMMAND sh ${mpi_dir}/test_gz_memory.sh $<TARGET_FILE:umbra_mpi> ${mpi_out}/gzbig)
  set_tests_properties(mpi_gz_memory PROPERTIES LABELS mpi TIMEOUT ${UMBRA_TEST_TIMEOUT})
  # A missing file, a truncated file, options refused early and late: every
  # rank exits non-zero within 10 s, one message, no output.
  add_test(NAME mpi_faults COMMAND sh ${mpi_dir}/test_faults.sh $<TARGET_FILE:umbra_tool> $<TARGET_FILE:umbra_mpi>
           ${UMBRA_SHARED_DATA} ${mpi_out}/faults)
  set_tests_properties(mpi_faults PROPERTIES LABELS mpi TIMEOUT ${UMBRA_TEST_TIMEOUT})
endif()
