// One compiled variant of lubdyn-shear; the variants build in parallel.
#include "run.hpp"

template std::unique_ptr<shear::Run> shear::make_run_of<3, lubdyn::NoLubrication>(const shear::Params&);
