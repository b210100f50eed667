/* casadi_unit.c: compiles CasADi's generated casadi_model.c (build output, never edited)
 * under the wrapper's strict flags. CasADi's fixed function signature leaves work arguments
 * unused in simple functions; that one warning is silenced here, for that file only. Its
 * symbols get hidden visibility like the rest of the library (only fmi2* are exported).
 */
#define CASADI_SYMBOL_EXPORT
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
#include "casadi_model.c"
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
