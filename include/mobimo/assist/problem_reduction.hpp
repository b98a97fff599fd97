#pragma once
// Problem reduction by object importance: plan on a small sub-problem first.
//
// Grounding is inherently large on domestic problems with many objects (pouring relates every pair
// of vessels), although a goal usually needs only a handful of them. Following incremental
// planning with object importance (Silver et al. 2021, "Planning with Learned Object Importance in
// Large Problem Instances using Graph Neural Networks"), with a graph score instead of a learned
// one: objects are taken from the init-state object graph (two objects are adjacent when they
// occur in the same initial atom), starting at the objects named in the goal and the domain
// constants, following at most `fanout` new neighbours per object up to `depth` edges. A plan of
// the reduced problem is checked on the full problem by the validator before it is returned; the
// planner enlarges fanout and depth until a plan validates, and falls back to the full problem.
#include <vector>

#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist {

/// Objects to keep (dim problem.objects.size(), 1 = keep): constants, goal objects and their
/// neighbourhood in the initial state limited by `fanout` and `depth`.
std::vector<char> importantObjects(const Domain& domain, const Problem& problem, int fanout,
                                   int depth);

/// `problem` restricted to the objects with keep[o] != 0 (domain constants and goal objects are
/// always kept): initial atoms that mention a dropped object are dropped, quantifiers range over
/// the kept objects. Object order is preserved.
Problem restrictProblem(const Domain& domain, const Problem& problem,
                        const std::vector<char>& keep);

}  // namespace mobimo::assist
