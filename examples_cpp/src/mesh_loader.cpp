#include "mesh_loader.hpp"

#include <OpenMesh/Core/IO/importer/ImporterT.hh>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dmom {
namespace {

/// OpenMesh's own importer, plus a record of every face and of the vertex copies it makes.
class RecordingImporter : public OpenMesh::IO::ImporterT<Mesh> {
public:
    RecordingImporter(Mesh& mesh, std::vector<FileFace>& faces,
                      std::vector<std::uint32_t>& copy_of)
        : OpenMesh::IO::ImporterT<Mesh>(mesh), faces_(faces), copy_of_(copy_of) {}

    using OpenMesh::IO::ImporterT<Mesh>::add_face;

    /// Records the face, lets OpenMesh add it, and notes which vertices it copied.
    OpenMesh::FaceHandle add_face(const VHandles& corners) override {
        FileFace face;
        for (auto vh : corners) face.corners.push_back(static_cast<std::uint32_t>(vh.idx()));
        const std::size_t before = n_vertices();
        const OpenMesh::FaceHandle fh = OpenMesh::IO::ImporterT<Mesh>::add_face(corners);
        const std::size_t after = n_vertices();
        copy_of_.resize(std::max(copy_of_.size(), after), kNotACopy);
        for (std::size_t v = before; v < after; ++v) copy_of_[v] = face.corners[v - before];
        face.fate = !fh.is_valid() ? FaceFate::dropped
                    : after > before ? FaceFate::split_off
                                     : FaceFate::kept;
        faces_.push_back(std::move(face));
        return fh;
    }

    static constexpr std::uint32_t kNotACopy = UINT32_MAX;

private:
    std::vector<FileFace>& faces_;
    std::vector<std::uint32_t>& copy_of_;
};

/// Lower-case file extension with its dot (".obj"), or "".
std::string extension_of(const std::string& path) {
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos) return "";
    std::string ext = path.substr(dot);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

/// Throws unless a PLY file's header is made only of the keywords PLY defines and ends with
/// `end_header`: OpenMesh 9's PLY reader loops forever on an unknown header line.
void check_ply_header(const std::string& path) {
    static const char* const keywords[] = {"ply",     "format",   "comment",   "obj_info",
                                           "element", "property", "end_header"};
    std::ifstream in(path, std::ios::binary);
    std::string line;
    for (int number = 1; number <= 10000 && std::getline(in, line); ++number) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const std::string word = line.substr(0, line.find(' '));
        if (number == 1 && word != "ply") break;
        if (std::find(std::begin(keywords), std::end(keywords), word) == std::end(keywords))
            throw std::runtime_error(path + ": malformed PLY header, line " +
                                     std::to_string(number) + ": '" + line.substr(0, 60) + "'");
        if (word == "end_header") return;
    }
    throw std::runtime_error(path + ": not a PLY file (no 'ply' ... 'end_header' header)");
}

/// A text file's lines that are neither blank nor '#' comments (trailing '\r' removed), and
/// whether it had comment lines.
struct ContentLines {
    std::vector<std::string> lines;
    bool had_comments = false;
};

ContentLines content_lines(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    ContentLines content;
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const auto first = line.find_first_not_of(" \t");
        if (first == std::string::npos) continue;
        if (line[first] == '#')
            content.had_comments = true;
        else
            content.lines.push_back(line);
    }
    return content;
}

/// Throws unless the content `lines` of an ASCII OFF file hold every vertex and face its
/// header promises, each face naming only vertices the file has. OpenMesh 9's OFF reader does
/// not stop at the end of the file: it keeps "reading" vertices and faces from a failed stream
/// into uninitialised variables, so a truncated file loads as garbage or not at all,
/// differently from run to run. Returns false for the files it leaves to OpenMesh: binary
/// OFF, "nOFF", no OFF keyword.
bool check_off_counts(const std::string& path, const std::vector<std::string>& lines) {
    if (lines.empty()) return false;  // OpenMesh reports it as empty
    std::istringstream header(lines[0]);
    std::string keyword, after_keyword, word;
    header >> keyword;
    std::getline(header, after_keyword);
    if (keyword.size() < 3 || keyword.compare(keyword.size() - 3, 3, "OFF") != 0) return false;
    // "nOFF" puts a dimension line before the counts; rare enough to leave to OpenMesh.
    if (keyword.find('n') != std::string::npos) return false;
    if (std::istringstream(after_keyword) >> word && word == "BINARY") return false;
    // The counts follow the keyword on its own line or on the next one.
    std::size_t next = 1;
    const std::string count_text =
        !word.empty() ? after_keyword : (lines.size() > next ? lines[next++] : "");
    std::istringstream counts(count_text);
    long long vertex_count = -1, face_count = -1;
    if (!(counts >> vertex_count >> face_count) || vertex_count < 0 || face_count < 0)
        throw std::runtime_error(path + ": malformed OFF header (no vertex and face counts)");
    const auto missing = [&](const std::string& what) {
        return std::runtime_error(path + ": truncated OFF file: the header promises " +
                                  std::to_string(vertex_count) + " vertices and " +
                                  std::to_string(face_count) + " faces, and the file does not have " +
                                  what);
    };
    const std::size_t vertex_lines = lines.size() - next;
    if (vertex_lines < static_cast<std::size_t>(vertex_count))
        throw missing("them (" + std::to_string(vertex_lines) + " vertex lines)");
    for (long long f = 0; f < face_count; ++f) {
        const std::size_t at = next + static_cast<std::size_t>(vertex_count + f);
        if (at >= lines.size())
            throw missing("them (" + std::to_string(f) + " face lines)");
        std::istringstream face(lines[at]);
        long long corners = -1;
        face >> corners;
        if (corners < 0) throw missing("face " + std::to_string(f) + "'s corner count");
        for (long long c = 0; c < corners; ++c) {
            long long index = -1;
            if (!(face >> index) || index < 0 || index >= vertex_count)
                throw missing("the vertices face " + std::to_string(f) + " names ('" +
                              lines[at].substr(0, 60) + "')");
        }
    }
    return true;
}

/// `lines` as one text, a line each.
std::string joined(const std::vector<std::string>& lines) {
    std::string text;
    for (const auto& line : lines) text += line + '\n';
    return text;
}

/// Number of face ("f") statements in an OBJ file.
std::size_t count_obj_face_lines(const std::string& path) {
    std::ifstream in(path);
    std::size_t count = 0;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string keyword;
        count += (words >> keyword) && keyword == "f";
    }
    return count;
}

/// Fills `loaded` from `path`; `from_text` (if non-empty) replaces the file's content. False
/// when OpenMesh fails or a face names a vertex that does not exist.
bool read_into(LoadedMesh& loaded, const std::string& path, const std::string& from_text) {
    loaded.mesh.clear();
    loaded.faces.clear();
    loaded.mesh.request_vertex_status();
    loaded.mesh.request_edge_status();
    loaded.mesh.request_face_status();
    std::vector<std::uint32_t> copy_of;
    RecordingImporter importer(loaded.mesh, loaded.faces, copy_of);
    OpenMesh::IO::Options options;
    bool ok;
    if (from_text.empty()) {
        ok = OpenMesh::IO::IOManager().read(path, importer, options);
    } else {
        std::istringstream text(from_text);
        ok = OpenMesh::IO::IOManager().read(text, extension_of(path), importer, options);
    }
    copy_of.resize(loaded.mesh.n_vertices(), RecordingImporter::kNotACopy);
    loaded.file_vertex.assign(copy_of.size(), 0);
    loaded.om_vertex.clear();
    for (std::size_t v = 0; v < copy_of.size(); ++v) {
        if (copy_of[v] != RecordingImporter::kNotACopy) continue;
        loaded.file_vertex[v] = static_cast<std::uint32_t>(loaded.om_vertex.size());
        loaded.om_vertex.push_back(static_cast<std::uint32_t>(v));
    }
    // Face corners and copies name OpenMesh handles; in the file's numbering the originals
    // are counted without the copies OpenMesh interleaved.
    for (std::size_t v = 0; v < copy_of.size(); ++v)
        if (copy_of[v] != RecordingImporter::kNotACopy)
            loaded.file_vertex[v] = loaded.file_vertex[copy_of[v]];
    for (auto& face : loaded.faces) {
        const bool valid = std::all_of(face.corners.begin(), face.corners.end(), [&](auto c) {
            return c < loaded.file_vertex.size();
        });
        if (!valid) return false;  // an index outside the file: truncated or malformed
        for (auto& c : face.corners) c = loaded.file_vertex[c];
    }
    return ok;
}

}  // namespace

std::size_t LoadedMesh::face_count(FaceFate fate) const {
    return static_cast<std::size_t>(std::count_if(
        faces.begin(), faces.end(), [fate](const FileFace& f) { return f.fate == fate; }));
}

LoadedMesh load_mesh(const std::string& path) {
    if (!std::ifstream(path)) throw std::runtime_error(path + ": cannot open file");
    if (extension_of(path) == ".ply") check_ply_header(path);
    LoadedMesh loaded;
    // An ASCII OFF is checked against its header and, if it has comment lines, read from
    // memory without them: OpenMesh 9's OFF reader takes a comment after the header for the
    // counts and goes on with uninitialised ones.
    std::string text;
    if (extension_of(path) == ".off") {
        const ContentLines content = content_lines(path);
        if (check_off_counts(path, content.lines) && content.had_comments) {
            text = joined(content.lines);
            loaded.off_comments_stripped = true;
        }
    }
    if (!read_into(loaded, path, text))
        throw std::runtime_error(path + ": OpenMesh cannot read this file (or a face refers to"
                                        " a vertex the file does not have)");
    if (loaded.mesh.n_vertices() == 0)
        throw std::runtime_error(path + ": empty mesh (OpenMesh read no vertices)");
    if (loaded.faces.empty())
        throw std::runtime_error(path + ": empty mesh (no faces; point clouds are not meshes)");
    if (extension_of(path) == ".obj") {
        const std::size_t lines = count_obj_face_lines(path);
        loaded.skipped_face_count = lines > loaded.faces.size() ? lines - loaded.faces.size() : 0;
    }
    return loaded;
}

void write_mesh(const Mesh& mesh, const std::string& path) {
    if (!OpenMesh::IO::write_mesh(mesh, path))
        throw std::runtime_error(path + ": OpenMesh cannot write this file");
}

}  // namespace dmom
