// Status agreement and the gathers of distributed frames (mpi_frame.h).
#include "pcube/mpi_frame.h"

#include <limits>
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

std::vector<std::vector<std::uint8_t>> GatherBytes(MPI_Comm comm, const std::vector<std::uint8_t>& mine) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  // A brick's hits are at most 29 bytes a pixel of a 16384² image: beyond int counts, refused
  // by the caller's image size check long before; checked here all the same.
  if (mine.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) MPI_Abort(comm, 1);
  const int count = static_cast<int>(mine.size());
  std::vector<int> counts(rank == 0 ? static_cast<std::size_t>(size) : 0), offsets(counts.size());
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  std::vector<std::uint8_t> all;
  if (rank == 0) {
    long long total = 0;
    for (int r = 0; r < size; ++r) {
      offsets[static_cast<std::size_t>(r)] = static_cast<int>(total);
      total += counts[static_cast<std::size_t>(r)];
    }
    if (total > std::numeric_limits<int>::max()) MPI_Abort(comm, 1);
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(), MPI_BYTE, 0, comm);
  std::vector<std::vector<std::uint8_t>> out;
  for (int r = 0; rank == 0 && r < size; ++r) {
    const auto* p = all.data() + offsets[static_cast<std::size_t>(r)];
    out.emplace_back(p, p + counts[static_cast<std::size_t>(r)]);
  }
  return out;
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
