# Writes radiosity.1, a man page holding the program's own --help and serve --help, so the two
# cannot differ.
# Run as: cmake -DPROGRAM=path/radiosity -DVERSION=0.1.0 -DOUTPUT=radiosity.1 -P man_page.cmake
execute_process(COMMAND "${PROGRAM}" --help OUTPUT_VARIABLE help RESULT_VARIABLE failed)
if(failed)
  message(FATAL_ERROR "${PROGRAM} --help failed: ${failed}")
endif()
execute_process(COMMAND "${PROGRAM}" serve --help OUTPUT_VARIABLE serve_help
                RESULT_VARIABLE failed)
if(failed)
  message(FATAL_ERROR "${PROGRAM} serve --help failed: ${failed}")
endif()
# roff: a backslash is \e, and a line that starts with . or ' would be a request.
foreach(text help serve_help)
  string(REPLACE "\\" "\\e" ${text} "${${text}}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" ${text} "${${text}}")
endforeach()
file(WRITE "${OUTPUT}" ".TH RADIOSITY 1 \"\" \"radiosity ${VERSION}\" \"User Commands\"\n"
                       ".SH NAME\nradiosity \\- diffuse global illumination by the radiosity method\n"
                       ".SH SYNOPSIS\n.B radiosity\nSCENE [OPTIONS]\n.br\n"
                       ".B radiosity serve\nSCENE [--port N] [--host H] [OPTIONS]\n"
                       ".SH DESCRIPTION\n.nf\n${help}.fi\n"
                       ".SH LIVE MODE\n.nf\n${serve_help}.fi\n")
