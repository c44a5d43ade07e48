# write_if_changed(path content): writes `content` to `path` unless it holds it already, so that
# a generated header that did not change recompiles nothing.
function(write_if_changed path content)
  set(previous "")
  if(EXISTS "${path}")
    file(READ "${path}" previous)
  endif()
  if(NOT previous STREQUAL content)
    file(WRITE "${path}" "${content}")
  endif()
endfunction()
