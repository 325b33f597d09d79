// The one translation unit of a program that compiles drl's ready-made localizers
// (drl/adapters/ready_made.hpp); every other file only declares them.
#include <drl/adapters/ready_made_definitions.hpp>
