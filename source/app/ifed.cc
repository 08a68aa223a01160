// ifed-heart: the application. Everything is in the project library.
#include <ifed/scene/application.h>

int
main(int argc, char **argv)
{
  return ifed::ifed_main(argc, argv);
}
