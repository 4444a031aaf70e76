// Interleaved gradient noise: a per-pixel pseudo-random value in [0, 1) from the pixel
// position, without a texture. Jimenez 2014, "Next Generation Post Processing in Call of Duty:
// Advanced Warfare", SIGGRAPH Advances in Real-Time Rendering course, slide 123.
#ifndef NOISE_GLSL
#define NOISE_GLSL

// fract(52.9829189 * fract(dot(p, (0.06711056, 0.00583715)))): the inner fract is a
// gradient along a direction that makes neighbouring pixels differ by ~0.067 and ~0.0058; the
// outer fract folds 53 periods of it, which spreads consecutive pixels over [0, 1).
float interleaved_gradient_noise(vec2 screen_pos) {
    return fract(52.9829189 * fract(dot(screen_pos, vec2(0.06711056, 0.00583715))));
}

// Temporal variant: the position moves by frame * 5.588238 pixels along the diagonal each
// frame, so TAA accumulates a different pattern every frame (Jimenez 2014).
float interleaved_gradient_noise(vec2 screen_pos, uint frame) {
    screen_pos += float(frame) * 5.588238;
    return interleaved_gradient_noise(screen_pos);
}

#endif // NOISE_GLSL
