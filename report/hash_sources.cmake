# Writes OUT: a header defining WINGMAN_SET_CODE_HASH, the SHA-256 of the files listed in LIST
# (one path per line, named relative to ROOT) and of the build's compiler and flags: what plans and checks an
# evaluation set, so that the set cache replans after a change there and only then.
file(STRINGS "${LIST}" files)
set(text "${EXTRA}\n")
foreach(f IN LISTS files)
  file(SHA256 "${f}" h)
  file(RELATIVE_PATH name "${ROOT}" "${f}")
  string(APPEND text "${name} ${h}\n")
endforeach()
string(SHA256 hash "${text}")
set(content "#pragma once\n#define WINGMAN_SET_CODE_HASH \"${hash}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL content)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${content}")
