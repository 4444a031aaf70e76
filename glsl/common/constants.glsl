// Mathematical constants of the Himalaya common shader library.
// `const float`, so they fold at compile time and cost no uniform bandwidth.
#ifndef CONSTANTS_GLSL
#define CONSTANTS_GLSL

const float PI      = 3.14159265358979323846;
const float TWO_PI  = 6.28318530717958647692;   // full circle
const float HALF_PI = 1.57079632679489661923;   // quarter circle
const float INV_PI  = 0.31830988618379067154;   // Lambertian normalisation, saves a division
const float EPSILON = 0.0001;                   // floor for denominators that may reach zero

#endif // CONSTANTS_GLSL
