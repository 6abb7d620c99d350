// Status agreement and the gathers of distributed frames (mpi_frame.h).
#include "pcube/mpi_frame.h"

#include <algorithm>
#include <string>

namespace pcube {

Status AgreeStatus(MPI_Comm comm, const Status& mine) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int mine_failed = mine.ok() ? size : rank, first = size, failed = mine.ok() ? 0 : 1, failures = 0;
  MPI_Allreduce(&mine_failed, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == size) return Status();
  MPI_Allreduce(&failed, &failures, 1, MPI_INT, MPI_SUM, comm);
  std::string text = rank == first ? mine.message() : std::string();
  int length = static_cast<int>(text.size());
  MPI_Bcast(&length, 1, MPI_INT, first, comm);
  text.resize(static_cast<std::size_t>(length));
  MPI_Bcast(text.data(), length, MPI_CHAR, first, comm);
  // Where every rank failed (an option, a missing file) they failed alike: the message alone.
  return Status::Error(failures < size ? "rank " + std::to_string(first) + ": " + text : text);
}

void GatherBytes(MPI_Comm comm, const std::vector<std::uint8_t>& mine, std::vector<std::vector<std::uint8_t>>* received) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  // Point to point, in pieces of at most 1 GiB: MPI counts are ints, and a rank's hits of a
  // large image (29 bytes a pixel) or all ranks' together can pass 2 GiB.
  constexpr std::uint64_t kPiece = std::uint64_t{1} << 30;
  constexpr int kTag = 22;
  if (rank != 0) {
    const std::uint64_t count = mine.size();
    MPI_Send(&count, 1, MPI_UINT64_T, 0, kTag, comm);
    for (std::uint64_t at = 0; at < count; at += kPiece) {
      MPI_Send(mine.data() + at, static_cast<int>(std::min(kPiece, count - at)), MPI_BYTE, 0, kTag, comm);
    }
    return;
  }
  received->resize(static_cast<std::size_t>(size));
  for (int r = 1; r < size; ++r) {
    std::uint64_t count = 0;
    MPI_Recv(&count, 1, MPI_UINT64_T, r, kTag, comm, MPI_STATUS_IGNORE);
    std::vector<std::uint8_t>& bytes = (*received)[static_cast<std::size_t>(r)];
    bytes.resize(count);
    for (std::uint64_t at = 0; at < count; at += kPiece) {
      MPI_Recv(bytes.data() + at, static_cast<int>(std::min(kPiece, count - at)), MPI_BYTE, r, kTag, comm, MPI_STATUS_IGNORE);
    }
  }
}

std::vector<double> GatherValues(MPI_Comm comm, const std::vector<double>& values) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  std::vector<double> all(rank == 0 ? values.size() * static_cast<std::size_t>(size) : 0);
  MPI_Gather(values.data(), static_cast<int>(values.size()), MPI_DOUBLE, all.data(), static_cast<int>(values.size()), MPI_DOUBLE, 0,
             comm);
  return all;
}

}  // namespace pcube
