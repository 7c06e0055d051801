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
