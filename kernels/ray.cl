/* kernels/ray.cl: placeholder */
__kernel void ut_ray_placeholder(__global int *x) { x[0] = 0; }
