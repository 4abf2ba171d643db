# Writes the clearview-render(1) man page from the program's own --help text, so that the page
# and the program never disagree. Script mode:
#   cmake -DPROGRAM=<clearview-render> -DVERSION=<x.y> -DOUT=<clearview-render.1> -P ManPage.cmake
execute_process(COMMAND "${PROGRAM}" --help OUTPUT_VARIABLE help RESULT_VARIABLE status)
if(NOT status EQUAL 0)
    message(FATAL_ERROR "${PROGRAM} --help failed (${status})")
endif()
# roff: a backslash is written \e; a line may not begin with a dot or an apostrophe.
string(REPLACE "\\" "\\e" help "${help}")
string(REGEX REPLACE "\n([.'])" "\n\\\\&\\1" help "${help}")
# The first line is the summary; the rest is the option reference, kept in its own layout.
string(FIND "${help}" "\n" firstBreak)
string(SUBSTRING "${help}" 0 ${firstBreak} summary)
string(SUBSTRING "${help}" ${firstBreak} -1 reference)
string(REGEX REPLACE "^clearview-render: " "" summary "${summary}")
string(TIMESTAMP year "%Y" UTC)
file(WRITE "${OUT}.tmp" ".TH CLEARVIEW-RENDER 1 \"${year}\" \"ClearView ${VERSION}\" \"User Commands\"
.SH NAME
clearview-render \\- ${summary}
.SH SYNOPSIS
.B clearview-render
[\\fIINPUT\\fR] [\\fILAYERS\\fR] [\\fIOPTIONS\\fR] \\fB\\-\\-out\\fR \\fIFILE.png\\fR
.br
.B clearview-render
[\\fIINPUT\\fR] \\fB\\-\\-info\\fR
.SH DESCRIPTION
The renderer of the ClearView window, without a window: focus+context images of a CT (Kr\\[:u]ger,
Schneider and Westermann, IEEE Visualization 2006) for reports, scripts and batches. Inside the
hotspot the context (the skin) clears away but for its important parts, so that the focus (bone,
an organ, a segment) shows; outside it the context stays opaque. It needs no display: without a
GPU it renders through EGL on Mesa's llvmpipe.
.PP
The reference below is the program's own \\fB\\-\\-help\\fR.
.PP
.nf
.ft CR
${reference}
.ft R
.fi
.SH ENVIRONMENT
.TP
.B CLEARVIEW_SAMPLES
the folder of the bundled samples (default: ../share/clearview/samples beside the program)
.TP
.B CLEARVIEW_VOLUME_BUDGET_MB
the default of \\fB\\-\\-volume\\-budget\\fR
.TP
.B XDG_CACHE_HOME
where compiled GPU programs are kept between runs (clearview/programs)
.SH EXIT STATUS
0 success, 2 bad usage, 3 bad or inconsistent input or output (a message on standard error that
says what and where; no output file is left behind), 4 graphics failure (no suitable OpenGL).
.SH FILES
.TP
.I /usr/share/clearview/samples
the bundled sample CTs (\\fB\\-\\-sample head\\fR, \\fB\\-\\-sample abdomen\\fR) and their licences
.SH SEE ALSO
.BR clearview (1)
")
file(RENAME "${OUT}.tmp" "${OUT}")
