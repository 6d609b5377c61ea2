# Spectral analysis: the `psd` sink (Welch's method). Its transforms are FFTW's (Debian
# libfftw3-dev, found by pkg-config): well kept, any segment length, double precision (Debian's
# kissfft is built for float only, too coarse for matching scipy to 1e-10). FFTW is GPL-2+, so
# only this plugin links it; -DSENSORFLOW_EXCLUDE_FOLDERS=spectral builds without it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
sensorflow_add_plugin(spectral SOURCES spectral_plugin.cpp LIBRARIES PkgConfig::FFTW3)
