// The MPI side of distributed frames (pcube_mpi): the ranks agreeing on a failure, and the bricks'
// hits gathered for the composite (bricks.h). Every call is collective over `comm`.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <vector>

#include "pcube/status.h"

namespace pcube {

// Every rank's status made one: ok where all are ok, else on every rank the message of the
// lowest failing rank, "rank R: message" (the message alone where every rank failed). No rank
// waits on one that failed: all call it at the same step, failed or not.
Status AgreeStatus(MPI_Comm comm, const Status& mine);

// Direct send: every other rank's bytes to rank 0 (point to point, the size first, then pieces
// of at most 1 GiB: no int count limits them), into (*received)[rank] there (its own entry left
// alone, its vectors' capacity kept from call to call); the others only send. The composite's
// exchange: each rank sends only the bounding rectangle of its hits, which for bricks of a k-d
// split is about its share of the image.
void GatherBytes(MPI_Comm comm, const std::vector<std::uint8_t>& mine, std::vector<std::vector<std::uint8_t>>* received);

// Each rank's `values` (the same count on every rank) at rank 0, rank-major; empty elsewhere.
std::vector<double> GatherValues(MPI_Comm comm, const std::vector<double>& values);

}  // namespace pcube
