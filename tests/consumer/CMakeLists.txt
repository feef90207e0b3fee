# A project outside slds: only find_package(slds) (which finds Eigen, Ceres, glog and
# nlohmann_json itself) and the slds::slds target.
cmake_minimum_required(VERSION 3.16)
project(slds_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(slds 0.3 REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE slds::slds)
