/// \file
/// \brief Umbrella header: every public module of lubdyn.
#pragma once

#include <lubdyn/box/lees_edwards_box.hpp>
#include <lubdyn/core/error.hpp>
#include <lubdyn/core/types.hpp>
#include <lubdyn/init/particles.hpp>
#include <lubdyn/init/random_bidisperse.hpp>
#include <lubdyn/io/config_file.hpp>
#include <lubdyn/neighbors/cell_list.hpp>
#include <lubdyn/neighbors/pair.hpp>
#include <lubdyn/neighbors/pair_list.hpp>
#include <lubdyn/core/flow.hpp>
#include <lubdyn/neighbors/pair_geometry.hpp>
#include <lubdyn/hydro/assembly.hpp>
#include <lubdyn/hydro/lubrication.hpp>
#include <lubdyn/hydro/pair_operators.hpp>
#include <lubdyn/hydro/resistance_matrix.hpp>
#include <lubdyn/solver/eigen_solver.hpp>
#include <lubdyn/solver/linear_solver.hpp>
#include <lubdyn/solver/velocity_solver.hpp>
