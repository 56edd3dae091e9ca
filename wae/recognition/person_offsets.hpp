#pragma once
// Person offsets: a training augmentation that moves a clip from its person's way of doing an action
// to another training person's, so that the recognizer learns the action and not the person.
//
// Four training people (eight with their mirror images) do each action their own way: one stands
// with the arms lower, another walks faster. A recognizer learns those habits first (it tells the
// training takes apart long before a new person's clips: docs/results.md), and a new person has
// other ones. The cheapest part of a habit to take away is the person's average pose of the action,
// μ(p, a), the mean of every normalized frame of person p's sequences of action a. A training clip
// of p doing a becomes
//
//   x_t + μ(q, a) − μ(p, a)     for every frame t, q drawn uniformly from the other people with action a
//
// the same motion about q's average pose. A person is a subject and a side (a mirror image is a
// person of its own: its average pose is the subject's with left and right swapped).
//
//   wae::PersonOffsets offsets(data.train, labels);    // labels[n]: the action of data.train[n]
//   X.row(t * B + b) += offsets.draw(clip.sequence, rng).cast<float>();

#include <map>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "wae/motion/h36m.hpp"

namespace wae {

class PersonOffsets {
 public:
  // sequences: normalized, [N, D] each; labels[n] is sequence n's action. Throws when the two
  // disagree in length or the sequences in D.
  PersonOffsets(const std::vector<Sequence>& sequences, const std::vector<int>& labels);

  // μ(q, a) − μ(p, a) for sequence n's person p and action a, q drawn from `rng` among the other
  // people with a; zero (and no draw) when nobody else has it.
  Eigen::RowVectorXd draw(int sequence, std::mt19937_64& rng) const;

 private:
  using Person = std::pair<int, bool>;  // subject, mirrored
  struct Key {
    Person person;
    int label;
  };
  std::vector<Key> keys_;                                       // sequence n's person and action
  std::map<std::pair<Person, int>, Eigen::RowVectorXd> means_;  // μ(p, a)
  std::map<int, std::vector<Person>> people_;                   // action → its people, in order
};

}  // namespace wae
