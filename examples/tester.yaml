# Closure by a single-query tester instead of FINDFG: every C(n,3) triple tested by nsc
# (docs/testers.md); the answer is the same grasp set, found the slow way.
# Run: fcgrasp run examples/tester.yaml
name: tester
object:   {type: star, a: 0.3, k: 5}
contacts: {sampler: uniform, count: 60, seed: 0}
fans:     {builder: coulomb, friction: "1120/6351"}
closure:  {enumerator: bruteforce, tester: nsc}
rank:     {metric: epsilon, top: 5}
