// The one translation unit of a program that compiles drl's ready-made localizers
// (drl/pipeline/ready_made.hpp); every other file only declares them.
#define DRL_READY_MADE_INSTANTIATE
#include <drl/pipeline/ready_made.hpp>
