# The operator web page end to end: a fixture map with pending changes, the real mapserver, the
# page in Debian's chromium driven by playwright-core (web/node_modules, `npm ci` in web/).
# Exits 77 (skipped) only when /usr/bin/chromium is absent.
add_executable(fleet_e2e_fixture e2e_fixture.cc)
target_link_libraries(fleet_e2e_fixture PRIVATE rl_mapdb)
find_program(RL_NODE node)
if(RL_NODE)
  add_test(NAME web_review_e2e
           COMMAND ${RL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/review_e2e.mjs
                   --bin ${CMAKE_BINARY_DIR}/bin --fixture $<TARGET_FILE:fleet_e2e_fixture>
                   --out ${CMAKE_BINARY_DIR}/web_e2e)
  set_tests_properties(web_review_e2e PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
