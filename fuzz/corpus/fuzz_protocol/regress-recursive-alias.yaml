a: &a [x, x, xsmoother.max_step_m,, *a, *a, *a, *a, *a, *a]
c: $c [*b, *b, *€, *bÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ, *f, *f*h, *h,$*h, *h]
