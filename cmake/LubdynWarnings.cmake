# Warning flags for lubdyn's own targets (not propagated to users).
add_library(lubdyn_warnings INTERFACE)
target_compile_options(lubdyn_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
$<$<BOOL:${LUBDYN_WERROR}>:-Werror>)
