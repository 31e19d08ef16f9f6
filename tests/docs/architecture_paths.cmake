# docs/architecture.md names only files that exist: every `path` in backticks that starts with
# one of the project's folders (docs/, common/, robot/, ... , tests/) must be a file of the
# checkout. Fails naming each missing one.
file(READ ${ROOT}/docs/architecture.md text)
string(REPLACE "```" "" text "${text}")  # code fences are no paths
string(REGEX MATCHALL "`[^`\n]+`" quoted "${text}")
set(folders "bench|common|docs|drivers|examples|experiment|models|perception|python|robot|scenarios|sim|tests|tools|attention")
set(missing "")
set(checked 0)
foreach(q ${quoted})
  string(REGEX REPLACE "^`|`$" "" p "${q}")
  if(p MATCHES "^(${folders})/[A-Za-z0-9_./-]+\\.[a-z]+$")
    math(EXPR checked "${checked} + 1")
    if(NOT EXISTS ${ROOT}/${p})
      list(APPEND missing "${p}")
    endif()
  endif()
endforeach()
if(checked LESS 30)
  message(FATAL_ERROR "docs/architecture.md: only ${checked} file paths found; expected its file index")
endif()
if(missing)
  string(REPLACE ";" "\n  " missing "${missing}")
  message(FATAL_ERROR "docs/architecture.md names files that do not exist:\n  ${missing}")
endif()
message(STATUS "docs/architecture.md: all ${checked} file paths exist")

# The project is self-contained: no file of it cites the starting design document, which is not
# part of the project (its name is spelt in two pieces here so that this file does not cite it).
set(design "DESIGN" ".md")
string(CONCAT design ${design})
file(GLOB_RECURSE sources LIST_DIRECTORIES false
     ${ROOT}/*.cpp ${ROOT}/*.hpp ${ROOT}/*.md ${ROOT}/*.py ${ROOT}/*.yaml ${ROOT}/*.xml
     ${ROOT}/*.txt ${ROOT}/*.cmake ${ROOT}/*.sh ${ROOT}/*.pyi)
set(citing "")
foreach(f ${sources})
  if(f MATCHES "^${ROOT}/build/")
    continue()
  endif()
  file(STRINGS ${f} hits REGEX "${design}")
  if(hits)
    list(APPEND citing "${f}")
  endif()
endforeach()
if(citing)
  string(REPLACE ";" "\n  " citing "${citing}")
  message(FATAL_ERROR "files that cite ${design} (point at docs/ instead):\n  ${citing}")
endif()
