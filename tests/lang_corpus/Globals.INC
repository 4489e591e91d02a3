' project wide definitions
#define ER_VACUUM 8001
#define VacuumOn 12
#define Blow 13
#define VacOK 8
#define EStopIn 9
#ifdef SIMULATION
#define CYCLE_WAIT 0
#else
#define CYCLE_WAIT 1
#endif
#undef SIMULATION
#define MAX_PARTS 24
#define SQUARE(x) ((x) * (x))
#ifndef DEBUG
#define LOG_LEVEL 1
#else
#define LOG_LEVEL 3
#endif
Global Integer g_level
