/* kernels/zbuf.cl: placeholder */
__kernel void ut_zbuf_placeholder(__global int *x) { x[0] = 0; }
