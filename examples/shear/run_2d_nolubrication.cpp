// One compiled variant of lubdyn-shear; the variants build in parallel.
#include "run.hpp"

template int shear::run<2, lubdyn::NoLubrication>(const shear::Params&);
