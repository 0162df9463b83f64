# Per-target build settings: every parapick target calls parapick_target_defaults() so that the
# warnings and sanitizers are a property of our targets, never of the imported ones.

if(PARAPICK_SANITIZE)
  string(REPLACE "," ";" _parapick_sanitizers "${PARAPICK_SANITIZE}")
endif()

function(parapick_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(PARAPICK_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(PARAPICK_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${PARAPICK_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PUBLIC -fsanitize=${PARAPICK_SANITIZE})
  endif()
endfunction()
