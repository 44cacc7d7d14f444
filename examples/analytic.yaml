# An analytic outline: a superellipse |x/1.5|^4 + |y/0.8|^4 = 1, contacts evenly spaced
# by arc length, the exact friction ratio of the chapter (alpha ~ 10 degrees).
# Run: fcgrasp run examples/analytic.yaml
name: analytic
object:   {type: superellipse, a: 1.5, b: 0.8, p: 4.0}
contacts: {sampler: uniform, count: 120, seed: 0}
fans:     {builder: coulomb, friction: "1120/6351"}
closure:  {enumerator: findfg}
rank:     {metric: epsilon, top: 5}
