# check_manifest.cmake itself: on a small tree it passes when every database is pinned, and
# fails, naming the file, for a changed database, an unpinned one and a pinned one that is gone.
#   cmake -DCHECK=tests/search/check_manifest.cmake -DWORK=DIR -P check_manifest_refuses.cmake
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/results/study")
file(WRITE "${WORK}/results/a.db" "first database")
file(WRITE "${WORK}/results/study/b.db" "second database")
file(SHA256 "${WORK}/results/a.db" a)
file(SHA256 "${WORK}/results/study/b.db" b)
set(good "${a}  a.db\n${b}  study/b.db\n")

# Runs the check on WORK/results with `manifest`; `expect` is "pass" or text the failure names.
function(expect_check manifest expect)
  file(WRITE "${WORK}/SHA256SUMS" "${manifest}")
  execute_process(COMMAND ${CMAKE_COMMAND} -DRESULTS=${WORK}/results
                          -DMANIFEST=${WORK}/SHA256SUMS -P ${CHECK}
                  RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(expect STREQUAL "pass")
    if(NOT code EQUAL 0)
      message(FATAL_ERROR "a manifest that pins every database was refused: ${err}")
    endif()
  elseif(code EQUAL 0)
    message(FATAL_ERROR "the check passed, but should have said: ${expect}")
  elseif(NOT err MATCHES "${expect}")
    message(FATAL_ERROR "the check failed without saying '${expect}': ${err}")
  endif()
endfunction()

expect_check("${good}" pass)
expect_check("${a}  a.db\n" "study/b.db is published but not pinned")
expect_check("${good}${a}  gone.db\n" "gone.db is pinned in the manifest but not there")
expect_check("${b}  a.db\n${b}  study/b.db\n" "a.db has SHA-256 ${a}, the manifest pins ${b}")
expect_check("${good}not a line\n" "a line is not 'SHA256  PATH'")
file(APPEND "${WORK}/results/study/b.db" " changed")
expect_check("${good}" "study/b.db has SHA-256")
file(REMOVE_RECURSE "${WORK}")
message(STATUS "check_manifest.cmake refuses every mismatch")
