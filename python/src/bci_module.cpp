// The extension module mobimo._mobimo_bci, apart from mobimo._mobimo because the bci library
// links libtorch: loading it costs about 0.9 s, which `import mobimo` should not pay when the
// BCI is not used. mobimo.bci (python/mobimo/bci.py) imports it on first use.
#include "bindings.hpp"

#include <mobimo/bci/signal.hpp>

PYBIND11_MODULE(_mobimo_bci, m) {
  namespace py = pybind11;
  py::register_exception<mobimo::bci::SignalError>(m, "SignalError", PyExc_RuntimeError);
  mobimo::python::bindBci(m);
}
