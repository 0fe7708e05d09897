# wingman_transport: the transport interfaces, the learner inbox (validation, per-worker
# bookkeeping, bounded queue), the in-process transport and the dummy environment. No DDS.
add_library(wingman_transport STATIC learner_inbox.cpp inproc_transport.cpp dummy_env.cpp
            worker_loop.cpp segment_worker_loop.cpp actor_reports.cpp learner_service.cpp segment_service.cpp learner_run.cpp
            process.cpp weights_auth.cpp learner_resume.cpp learner_process.cpp dqn_learner.cpp
            on_policy_learner.cpp dqn_worker.cpp on_policy_actor.cpp)
target_include_directories(wingman_transport PUBLIC ${PROJECT_SOURCE_DIR})
# OpenSSL (already there for Fast DDS's security plugins): the weights' HMAC.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(wingman_transport PUBLIC wingman_common wingman_learner Threads::Threads
                      OpenSSL::Crypto)

# wingman_dds: the DDS edge, only *_dds.* files (Fast DDS, generated types, IDL <-> plain).
file(GLOB WINGMAN_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_dds.cpp)
add_library(wingman_dds STATIC ${WINGMAN_DDS_SOURCES})
target_link_libraries(wingman_dds PUBLIC wingman_transport wingman_idl fastrtps fastcdr)
target_compile_definitions(wingman_dds PRIVATE
  WINGMAN_DEFAULT_QOS_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/wingman.xml")
