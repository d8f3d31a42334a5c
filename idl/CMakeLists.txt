# idlc emits C; idlc_generate() gives an INTERFACE target whose .c would be
# recompiled by every consumer, so wrap it once in a static library.
idlc_generate(TARGET armstack_idl_gen FILES armstack.idl DEFAULT_EXTENSIBILITY final)
add_library(armstack_topics STATIC)
target_link_libraries(armstack_topics PUBLIC armstack_idl_gen CycloneDDS::ddsc)
set_target_properties(armstack_topics PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON)
add_library(armstack::topics ALIAS armstack_topics)
