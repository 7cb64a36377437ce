// SPDX-License-Identifier: MIT
//
// Umbrella header: the whole public API of clothsim.
#pragma once

#include "clothsim/animation.h"
#include "clothsim/assert.h"
#include "clothsim/body.h"
#include "clothsim/builtin_garments.h"
#include "clothsim/colliders.h"
#include "clothsim/config.h"
#include "clothsim/forces.h"
#include "clothsim/garment.h"
#include "clothsim/io/import.h"
#include "clothsim/landmarks.h"
#include "clothsim/mannequin.h"
#include "clothsim/mesh.h"
#include "clothsim/metrics.h"
#include "clothsim/pose.h"
#include "clothsim/regions.h"
#include "clothsim/result.h"
#include "clothsim/skeleton.h"
#include "clothsim/skin_transfer.h"
#include "clothsim/skinned_mesh.h"
#include "clothsim/skinning.h"
#include "clothsim/spatial_index.h"
#include "clothsim/spring_network.h"
#include "clothsim/types.h"
