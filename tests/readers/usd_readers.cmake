# Independent readers of the USD writer's layers (included from tests/CMakeLists.txt).
# TinyUSDZ under node; skipped (exit 77) when node or the npm package is missing.
if(TARGET test_usd_export)
  add_test(NAME usd_tinyusdz_reader
           COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/usd_tinyusdz.sh $<TARGET_FILE:test_usd_export>
                   ${SS_TEST_OUTPUT_DIR}/usd_tinyusdz)
  set_tests_properties(usd_tinyusdz_reader PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                       LABELS readers ENVIRONMENT "SS_TOOLS_DIR=${CMAKE_BINARY_DIR}/tools")
endif()
