# `swarmgrid serve`: its JSON API over HTTP (every endpoint, bad requests, path traversal, the
# token and the bind rule) and the page in a real browser (Debian's headless Chromium).
add_executable(serve_api_test serve_api_test.cpp)
target_link_libraries(serve_api_test PRIVATE swarmgrid_serve swarmgrid_test_support PkgConfig::HTTPLIB
                                             nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(serve_api_test PROPERTIES LABELS serve TIMEOUT 300)

# The browser test saves its screenshot here: build/tests/serve/dashboard.png.
add_test(NAME serve_browser_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py
                 --swarmgrid $<TARGET_FILE:swarmgrid> --out ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(serve_browser_test PROPERTIES LABELS "serve;browser" TIMEOUT 400)
