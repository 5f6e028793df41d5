#include "virial/core/communicator.hpp"

#include <limits>
#include <numeric>
#include <stdexcept>

namespace virial {

Communicator::Communicator(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

void Communicator::barrier() const { MPI_Barrier(comm_); }

std::string Communicator::broadcast(const std::string& text, int root) const {
  unsigned long long length = broadcast<unsigned long long>(text.size(), root);
  std::string out = rank_ == root ? text : std::string(length, '\0');
  MPI_Bcast(out.data(), static_cast<int>(length), MPI_CHAR, root, comm_);
  return out;
}

std::string Communicator::first_nonempty(const std::string& message) const {
  int mine = message.empty() ? size_ : rank_;
  int first = min(mine);
  if (first == size_) return {};
  return broadcast(message, first);
}

std::vector<std::byte> Communicator::all_to_all_bytes(std::span<const std::byte> send,
                                                      std::span<const std::size_t> send_counts,
                                                      std::vector<std::size_t>& receive_counts) const {
  // Counts travel as 64-bit numbers; the payload as MPI_BYTE with int counts, which caps
  // one rank pair at 2 GiB per exchange (domain exchanges are far below that).
  std::vector<unsigned long long> send64(send_counts.begin(), send_counts.end()), recv64(size_);
  MPI_Alltoall(send64.data(), 1, MPI_UNSIGNED_LONG_LONG, recv64.data(), 1, MPI_UNSIGNED_LONG_LONG, comm_);
  std::vector<int> scount(size_), sdispl(size_), rcount(size_), rdispl(size_);
  receive_counts.assign(size_, 0);
  unsigned long long soff = 0, roff = 0;
  for (int r = 0; r < size_; ++r) {
    if (send64[r] > static_cast<unsigned long long>(std::numeric_limits<int>::max()) ||
        soff > static_cast<unsigned long long>(std::numeric_limits<int>::max()) ||
        roff > static_cast<unsigned long long>(std::numeric_limits<int>::max()))
      throw std::runtime_error("all_to_all_bytes: more than 2 GiB in one exchange; use more ranks");
    scount[r] = static_cast<int>(send64[r]);
    rcount[r] = static_cast<int>(recv64[r]);
    sdispl[r] = static_cast<int>(soff);
    rdispl[r] = static_cast<int>(roff);
    receive_counts[r] = recv64[r];
    soff += send64[r];
    roff += recv64[r];
  }
  std::vector<std::byte> received(roff);
  MPI_Alltoallv(send.data(), scount.data(), sdispl.data(), MPI_BYTE, received.data(), rcount.data(),
                rdispl.data(), MPI_BYTE, comm_);
  return received;
}

}  // namespace virial
