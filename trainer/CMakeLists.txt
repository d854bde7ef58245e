# The offline trainer: datasets, the training loop, the evaluator (library scat_trainer) and
# the scat-train / scat-eval command lines.
scat_component(${CMAKE_CURRENT_SOURCE_DIR} scat_trainer LIBS yaml-cpp)
