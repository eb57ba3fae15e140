//! Sounds, FFT convolution and spectrograms.
