#pragma once
// A team of processes as threads of one test (maxent::Team without MPI).
#include <gtest/gtest.h>

#include <barrier>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <span>
#include <vector>

#include "maxent/path_sums.hpp"

namespace routepref::maxent {

// Processes as threads of this one (for the test): exchange() waits for all, then copies into
// each process's arrays the places that the others filled for it, the sizes checked.
class ThreadTeam {
  public:
    explicit ThreadTeam(int size) : m_sync(size), m_posted(static_cast<std::size_t>(size)) {
        for (int r = 0; r < size; ++r) m_members.emplace_back(*this, r);
    }
    const Team& member(int r) const { return m_members[static_cast<std::size_t>(r)]; }

  private:
    struct Member : Team {
        Member(ThreadTeam& t, int r) : team(t), r(r) {}
        ThreadTeam& team;
        int r;
        int rank() const override { return r; }
        int size() const override { return static_cast<int>(team.m_members.size()); }
        void exchange(std::span<const std::vector<std::vector<Span>>> from) const override {
            const auto me = static_cast<std::size_t>(r);
            team.m_posted[me] = from;
            team.m_sync.arrive_and_wait();
            for (std::size_t q = 0; q < from.size(); ++q) {
                if (q == me) continue;
                const auto& theirs = team.m_posted[q][q][me];
                ASSERT_EQ(theirs.size(), from[q][me].size());
                for (std::size_t i = 0; i < theirs.size(); ++i) {
                    ASSERT_EQ(theirs[i].bytes, from[q][me][i].bytes);
                    std::memcpy(from[q][me][i].data, theirs[i].data, theirs[i].bytes);
                }
            }
            team.m_sync.arrive_and_wait();
        }
        void post(std::span<const std::byte> bytes) const override {
            const std::lock_guard lock(team.m_mutex);
            for (std::size_t q = 0; q < team.m_members.size(); ++q)
                if (q != static_cast<std::size_t>(r))
                    team.m_mail[{r, q}].emplace_back(bytes.begin(), bytes.end());
            team.m_arrived.notify_all();
        }
        void take(int from, std::span<std::byte> bytes) const override {
            std::unique_lock lock(team.m_mutex);
            auto& mail = team.m_mail[{from, static_cast<std::size_t>(r)}];
            team.m_arrived.wait(lock, [&] { return !mail.empty(); });
            ASSERT_EQ(mail.front().size(), bytes.size());
            std::copy(mail.front().begin(), mail.front().end(), bytes.begin());
            mail.pop_front();
        }
        void settle() const override {}
        bool posted(int from) const override {
            const std::lock_guard lock(team.m_mutex);
            return !team.m_mail[{from, static_cast<std::size_t>(r)}].empty();
        }
    };
    std::barrier<> m_sync;
    std::vector<std::span<const std::vector<std::vector<Team::Span>>>> m_posted;
    std::deque<Member> m_members;
    // what process `from` posted for process `to`, in order
    std::mutex m_mutex;
    std::condition_variable m_arrived;
    std::map<std::pair<int, std::size_t>, std::deque<std::vector<std::byte>>> m_mail;
};

}  // namespace routepref::maxent
