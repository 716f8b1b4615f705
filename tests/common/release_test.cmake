# cmake/release.cmake names the tree a binary is built from: on a scratch git repository, a
# clean tree gives `git describe`; a change to a product file, or an untracked one, gives
# "-dirty+HASH", HASH the first 12 hex digits of the SHA-256 of `git diff HEAD --binary` (then
# each untracked file's path and SHA-256); another change gives another HASH; a change under
# tests/ or docs/ alone leaves the release clean.
#   cmake -DRELEASE=cmake/release.cmake -DWORK=DIR -P release_test.cmake
cmake_minimum_required(VERSION 3.25)
find_program(GIT git REQUIRED)
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/repo/src" "${WORK}/repo/tests" "${WORK}/repo/docs")
set(repo "${WORK}/repo")
function(git)
  execute_process(COMMAND ${GIT} -c user.name=t -c user.email=t@t -c init.defaultBranch=main ${ARGN}
                  WORKING_DIRECTORY ${repo} RESULT_VARIABLE code OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "git ${ARGN}: ${err}")
  endif()
endfunction()
# The release release.cmake writes for the scratch tree now.
function(release out)
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${repo} -DOUT=${WORK}/release.h
                          -DFALLBACK=0.0.0 -P ${RELEASE} RESULT_VARIABLE code ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "release.cmake failed: ${err}")
  endif()
  file(READ "${WORK}/release.h" text)
  if(NOT text MATCHES "#define SWARMGRID_RELEASE \"([^\"]*)\"")
    message(FATAL_ERROR "release.h without SWARMGRID_RELEASE: ${text}")
  endif()
  set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
endfunction()
function(expect what actual expected)
  if(NOT actual STREQUAL expected)
    message(FATAL_ERROR "${what}: release '${actual}', expected '${expected}'")
  endif()
endfunction()

file(WRITE "${repo}/src/a.cpp" "int a = 1;\n")
file(WRITE "${repo}/tests/t.cpp" "int t = 1;\n")
file(WRITE "${repo}/docs/d.md" "doc\n")
git(init -q)
git(add -A)
git(commit -q -m first)
execute_process(COMMAND ${GIT} rev-parse --short HEAD WORKING_DIRECTORY ${repo}
                OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE)
release(clean)
expect("a clean tree" "${clean}" "${head}")

file(WRITE "${repo}/tests/t.cpp" "int t = 2;\n")
file(WRITE "${repo}/docs/d.md" "changed doc\n")
release(tests_only)
expect("a change under tests/ and docs/ only" "${tests_only}" "${head}")

file(WRITE "${repo}/src/a.cpp" "int a = 2;\n")
execute_process(COMMAND ${GIT} diff HEAD --binary -- . ":(exclude)tests" ":(exclude)docs"
                WORKING_DIRECTORY ${repo} OUTPUT_VARIABLE diff)
string(SHA256 hash "${diff}")
string(SUBSTRING "${hash}" 0 12 hash)
release(dirty)
expect("a changed product file" "${dirty}" "${head}-dirty+${hash}")

file(WRITE "${repo}/src/a.cpp" "int a = 3;\n")
release(other)
if(other STREQUAL dirty OR NOT other MATCHES "^${head}-dirty\\+[0-9a-f]+$")
  message(FATAL_ERROR "another change gives '${other}' (the first gave '${dirty}')")
endif()

file(WRITE "${repo}/src/a.cpp" "int a = 1;\n")
file(WRITE "${repo}/src/new.cpp" "int n = 1;\n")
file(SHA256 "${repo}/src/new.cpp" new_hash)
string(SHA256 hash "src/new.cpp\n${new_hash}\n")
string(SUBSTRING "${hash}" 0 12 hash)
release(untracked)
expect("an untracked product file" "${untracked}" "${head}-dirty+${hash}")

file(REMOVE_RECURSE "${WORK}")
message(STATUS "release.cmake names clean and dirty trees")
